// Point clouds: the scalar types of PLY and PCD fields, decoded, encoded and parsed.
#include "point_cloud_internal.hpp"

#include <cmath>
#include <limits>

namespace georient::point_cloud_internal {

std::optional<Scalar> ply_scalar_from_name(const std::string& s) {
  if (s == "char" || s == "int8") return Scalar::kInt8;
  if (s == "uchar" || s == "uint8") return Scalar::kUInt8;
  if (s == "short" || s == "int16") return Scalar::kInt16;
  if (s == "ushort" || s == "uint16") return Scalar::kUInt16;
  if (s == "int" || s == "int32") return Scalar::kInt32;
  if (s == "uint" || s == "uint32") return Scalar::kUInt32;
  if (s == "float" || s == "float32") return Scalar::kFloat32;
  if (s == "double" || s == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

const char* ply_scalar_name(Scalar t) {
  switch (t) {
    case Scalar::kInt8:
      return "char";
    case Scalar::kUInt8:
      return "uchar";
    case Scalar::kInt16:
      return "short";
    case Scalar::kUInt16:
      return "ushort";
    case Scalar::kInt32:
      return "int";
    case Scalar::kUInt32:
      return "uint";
    case Scalar::kFloat32:
      return "float";
    case Scalar::kFloat64:
      return "double";
    case Scalar::kInt64:
    case Scalar::kUInt64:
      break;
  }
  return nullptr;  // PLY has no 64-bit integers
}

std::size_t scalar_size(Scalar t) {
  switch (t) {
    case Scalar::kInt8:
    case Scalar::kUInt8:
      return 1;
    case Scalar::kInt16:
    case Scalar::kUInt16:
      return 2;
    case Scalar::kInt32:
    case Scalar::kUInt32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kInt64:
    case Scalar::kUInt64:
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

char pcd_type_letter(Scalar t) {
  if (is_float(t)) return 'F';
  return (t == Scalar::kInt8 || t == Scalar::kInt16 || t == Scalar::kInt32 || t == Scalar::kInt64)
             ? 'I'
             : 'U';
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Exact for every type but the 64-bit integers (used for coordinates and normals only, which
// must not be 64-bit integers).
double decode_scalar(const char* p, Scalar t, bool swap) {
  switch (t) {
    case Scalar::kInt8:
      return load<std::int8_t>(p, false);
    case Scalar::kUInt8:
      return load<std::uint8_t>(p, false);
    case Scalar::kInt16:
      return load<std::int16_t>(p, swap);
    case Scalar::kUInt16:
      return load<std::uint16_t>(p, swap);
    case Scalar::kInt32:
      return load<std::int32_t>(p, swap);
    case Scalar::kUInt32:
      return load<std::uint32_t>(p, swap);
    case Scalar::kInt64:
      return static_cast<double>(load<std::int64_t>(p, swap));
    case Scalar::kUInt64:
      return static_cast<double>(load<std::uint64_t>(p, swap));
    case Scalar::kFloat32:
      return load<float>(p, swap);
    case Scalar::kFloat64:
      return load<double>(p, swap);
  }
  return 0.0;
}

// Binary scalar -> ascii token (integers as integers, float in float's shortest form).
void append_scalar_text(const char* p, Scalar t, bool swap, std::string& out) {
  switch (t) {
    case Scalar::kFloat32:
      return append_shortest(out, load<float>(p, swap));
    case Scalar::kFloat64:
      return append_shortest(out, load<double>(p, swap));
    case Scalar::kInt64:
      return append_shortest(out, load<std::int64_t>(p, swap));
    case Scalar::kUInt64:
      return append_shortest(out, load<std::uint64_t>(p, swap));
    default:
      return append_shortest(out, static_cast<long long>(decode_scalar(p, t, swap)));
  }
}

template <typename T>
bool store_integer_token(std::string_view token, bool swap, std::string& out) {
  T v{};
  if (parse_number(token, v) == NumberError::kNone) {
    store(v, swap, out);
    return true;
  }
  double d;  // "3.0", "1e2": integral values written as floats
  if (parse_number(token, d) != NumberError::kNone || d != std::floor(d) ||
      d < static_cast<double>(std::numeric_limits<T>::min()) ||
      d > static_cast<double>(std::numeric_limits<T>::max()) || std::abs(d) > 9.0e15) {
    return false;
  }
  store(static_cast<T>(d), swap, out);
  return true;
}

// Ascii token -> binary scalar; false when the token is not a value of that type.
bool store_token(std::string_view token, Scalar t, bool swap, std::string& out) {
  switch (t) {
    case Scalar::kInt8:
      return store_integer_token<std::int8_t>(token, false, out);
    case Scalar::kUInt8:
      return store_integer_token<std::uint8_t>(token, false, out);
    case Scalar::kInt16:
      return store_integer_token<std::int16_t>(token, swap, out);
    case Scalar::kUInt16:
      return store_integer_token<std::uint16_t>(token, swap, out);
    case Scalar::kInt32:
      return store_integer_token<std::int32_t>(token, swap, out);
    case Scalar::kUInt32:
      return store_integer_token<std::uint32_t>(token, swap, out);
    case Scalar::kInt64:
      return store_integer_token<std::int64_t>(token, swap, out);
    case Scalar::kUInt64:
      return store_integer_token<std::uint64_t>(token, swap, out);
    case Scalar::kFloat32: {
      float v;
      if (parse_number(token, v) != NumberError::kNone) return false;
      store(v, swap, out);
      return true;
    }
    case Scalar::kFloat64: {
      double v;
      if (parse_number(token, v) != NumberError::kNone) return false;
      store(v, swap, out);
      return true;
    }
  }
  return false;
}

}  // namespace georient::point_cloud_internal
