// Files that a reader never sees half written: the content goes to a temporary file beside
// the target (same folder, so the final rename is atomic on POSIX file systems), which then
// replaces the target. On any failure the temporary is removed and the target is left as it
// was. Every tool writes its outputs (results, plots, calibration files) this way.
#ifndef FREEDOG_DATASETS_ATOMIC_FILE_H_
#define FREEDOG_DATASETS_ATOMIC_FILE_H_

#include <functional>
#include <string>

namespace freedog {

// `write` fills the temporary file at the path it is given (whose name ends like `path`'s,
// so that writers that pick the format by extension, cv::imwrite and cv::FileStorage, pick
// the target's) and returns false on failure; it may also throw. Throws std::runtime_error
// "cannot write <path>[: reason]" when writing or renaming fails, rethrows what `write` threw.
void WriteFileAtomically(const std::string& path,
                         const std::function<bool(const std::string& temporary)>& write);

// Writes `text` to `path` atomically (as above).
void WriteTextFileAtomically(const std::string& text, const std::string& path);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_ATOMIC_FILE_H_
