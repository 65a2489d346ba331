#include "datasets/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace freedog {

void WriteFileAtomically(const std::string& path,
                         const std::function<bool(const std::string& temporary)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  // Hidden, unique per process, and ending in the target's extension.
  const fs::path temporary =
      target.parent_path() /
      ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + target.extension().string());
  std::error_code ignored;
  try {
    if (!write(temporary.string())) {
      fs::remove(temporary, ignored);
      throw std::runtime_error("cannot write " + path);
    }
  } catch (...) {
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ignored);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

void WriteTextFileAtomically(const std::string& text, const std::string& path) {
  WriteFileAtomically(path, [&text](const std::string& temporary) {
    std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
    stream << text;
    stream.flush();
    return static_cast<bool>(stream);
  });
}

}  // namespace freedog
