// libFuzzer entry for the demonstration loader: any meta.json text must be read or rejected
// with an InputError -- never crash, hang, leak or run into undefined behaviour.
// The input is written to DIR/meta.json of one temporary directory per process (the reader takes
// a directory), then read with read_demonstration_meta.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"

namespace {

// One directory per process, removed when libFuzzer exits.
struct FuzzDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("drawerbench_fuzz_meta_" + std::to_string(::getpid()));
  FuzzDir() { std::filesystem::create_directories(path); }
  ~FuzzDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

const std::filesystem::path& fuzz_dir() {
  static const FuzzDir dir;
  return dir.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = fuzz_dir();
  {
    std::ofstream out(dir / "meta.json", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const auto meta = drawerbench::recording::read_demonstration_meta(dir);
    // Accepted: what the format promises must hold.
    for (std::size_t i = 0; i < meta.frames.size(); ++i) {
      if (meta.frames[i].index != static_cast<int>(i)) __builtin_trap();
      if (i > 0 && meta.frames[i].timestamp_s < meta.frames[i - 1].timestamp_s) __builtin_trap();
    }
    if (meta.intrinsics.width < 1 || meta.intrinsics.height < 1) __builtin_trap();
  } catch (const drawerbench::InputError&) {
  }
  return 0;
}
