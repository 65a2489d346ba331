// Runs a command line (an executable under test and its arguments) through the shell, its
// stdout and stderr captured in `log`; returns the exit status (-1 if it did not exit) and
// fills `output` with what it printed. For the tests that drive the freedog-* executables.
#ifndef FREEDOG_TESTS_RUN_TOOL_H_
#define FREEDOG_TESTS_RUN_TOOL_H_

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace freedog {

inline int RunTool(const std::string& command_line, const std::filesystem::path& log,
                   std::string* output = nullptr) {
  const std::string command = command_line + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  if (output) *output = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace freedog

#endif  // FREEDOG_TESTS_RUN_TOOL_H_
