// Shared by the camera-model readers and writers (colmap.cpp, bundler.cpp, eo_table.cpp).
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "georient/camera_model.hpp"
#include "georient/error.hpp"
#include "text/text.hpp"

namespace georient::camera_io {

// Shortest decimal that reads back to the same double (the text toolkit's, as every writer).
inline std::string number(double v) { return text::shortest(v); }

// Blank-separated fields of a line (a trailing '\r' is a blank).
std::vector<std::string_view> split_blanks(std::string_view line);
// Fields separated by `delimiter` (' ': runs of blanks), each trimmed of blanks.
std::vector<std::string_view> split_fields(std::string_view line, char delimiter);
std::string_view trim(std::string_view s);

// A finite double / an unsigned integer of a field; throws Error "where: what ("text") is not ...".
double parse_double(std::string_view field, const std::string& where, const char* what);
std::uint64_t parse_unsigned(std::string_view field, const std::string& where, const char* what,
                             std::uint64_t max = ~std::uint64_t{0});
std::int64_t parse_signed(std::string_view field, const std::string& where, const char* what);

// The whole file as bytes; Error naming the path when it cannot be read.
std::string read_whole_file(const std::string& path);

// The readers and writers of each format.
CameraModel read_colmap(const std::string& folder, bool binary);
std::vector<std::pair<std::string, std::string>> colmap_files(
    const CameraModel& model, const std::string& folder, bool binary,
    const std::vector<std::string>& comments);
CameraModel read_bundler(const std::string& path);
std::string bundler_text(const CameraModel& model, const std::vector<std::string>& comments);
CameraModel read_eo_table(const std::string& path);
std::string eo_table_text(const CameraModel& model, CameraModelFormat format,
                          const std::vector<std::string>& comments);
// Which EO flavour the first bytes of a file (`head`) announce; nullopt when none.
std::optional<CameraModelFormat> sniff_eo_table(const std::string& head, const std::string& path);

}  // namespace georient::camera_io
