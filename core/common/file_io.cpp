#include "core/common/file_io.hpp"

#include <fstream>
#include <system_error>

#include "core/common/input_error.hpp"

namespace drawerbench {

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw InputError(path.string(), "", "cannot open the file for writing",
                       "check that the folder exists and is writable");
    }
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp, ec);
      throw InputError(path.string(), "", "writing failed", "check the free disk space");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path.string(), "", "cannot replace the file: " + ec.message(),
                     "check the folder's permissions");
  }
}

}  // namespace drawerbench
