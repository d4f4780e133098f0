#pragma once
/// \file The fuzz targets' common part: each target gets bytes and hands them to a reader of
/// hmps as the file it reads. A reader may reject the bytes only with the exception of its
/// contract (io::InputError for the JSON formats and checkpoints, std::runtime_error for STL and
/// VTU); anything else escaping, a crash or a sanitizer report is a finding.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace hmps::fuzz {

/// A folder of this process for the inputs (created once, removed at exit), holding a closed
/// cube `part.stl` that domains may name.
const std::filesystem::path& work_dir();

/// Writes the bytes to `name` in work_dir() and returns its path.
std::filesystem::path input_file(const std::uint8_t* data, std::size_t size,
                                 const std::string& name);

}  // namespace hmps::fuzz

/// The libFuzzer entry point each target defines.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
