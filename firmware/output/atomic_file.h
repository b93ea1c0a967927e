// Atomic file output: content goes to a temporary file in the same folder, is flushed to disk,
// then renamed over the target. A crash (or kill -9) leaves either the old file or the new
// one, never a torn one.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace vantage::out {

// Writes `data` to `path` atomically; creates missing parent folders. Throws
// std::runtime_error naming the path and the system error.
void writeFileAtomic(const std::string& path, std::string_view data);

// Streams into `path` atomically: fill(out) writes the content; if it throws, the target is
// left untouched and the temporary file removed.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& fill);

// Whole file content; throws std::runtime_error when it cannot be read.
std::string readFile(const std::string& path);

}  // namespace vantage::out
