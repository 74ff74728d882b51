// What every fuzz target shares: the input written to a file of this process (the readers take
// paths), and the rule that a reader may refuse an input only by throwing.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace genu::fuzz {

// Writes the input to a file with the extension `ext` (e.g. ".stl") in /dev/shm (else the
// temporary folder), one per process and extension, and returns its path.
inline std::string InputFile(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                        ? "/dev/shm"
                                        : std::filesystem::temp_directory_path();
  const std::string path = (dir / ("genu_fuzz_" + std::to_string(::getpid()) + ext)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return path;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace genu::fuzz
