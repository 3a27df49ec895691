// Shared by the fuzz targets: a per-process scratch folder for inputs that the code under test
// reads from a path, and the rule for what a target may throw.
//
// Each target defines LLVMFuzzerTestOneInput. Built with -DAUVSIL_FUZZ=ON (clang, libFuzzer,
// ASan, UBSan) it is a fuzzer; in the normal build the same file is linked with replay_main.cpp
// into a replay program that runs every file of the target's corpus (ctest fuzz_replay_*).
// Expected outcome for bad input: ConfigError (a message naming the file and the field) or a
// documented refusal. Anything else (another exception, a crash, a sanitizer report, a hang)
// is a finding: fuzz_fail() aborts so libFuzzer keeps the input as a reproducer.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace auvsil::fuzz {

// The repo's source folder (config files the targets build on).
inline std::string source_dir() {
  if (const char* env = std::getenv("AUVSIL_SOURCE_DIR")) return env;
  return AUVSIL_FUZZ_SOURCE_DIR;
}

// A folder of this process's own, removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/auvsil_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

// Writes data to scratch_dir()/name and returns the path.
inline std::string write_scratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::perror(path.c_str());
    std::abort();
  }
  return path.string();
}

// A finding: say what and abort (libFuzzer saves the input; the replay test fails).
[[noreturn]] inline void fuzz_fail(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace auvsil::fuzz
