#pragma once

#include <filesystem>
#include <string>

namespace drawerbench {

// Writes `bytes` to `path` through a temporary file beside it and a rename, so readers see the
// old file or the new one, never half of it. Throws InputError naming the file (cannot open,
// write failed, cannot rename); the temporary file is removed on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

}  // namespace drawerbench
