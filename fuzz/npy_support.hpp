// A valid BARN path as an NPY file (v1 header, '<i8', shape (30, 2)) of our own: the Gazebo world
// target needs one beside the fuzzed world.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace ddpnav::fuzz {

inline std::string straight_npy_path() {
  std::string header = "{'descr': '<i8', 'fortran_order': False, 'shape': (30, 2), }";
  // NPY pads the header with spaces to a multiple of 64 bytes (magic and length included), ending in '\n'.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  for (std::int64_t col = 0; col < 30; ++col)
    for (const std::int64_t v : {std::int64_t{15}, col}) {
      char bytes[8];
      std::memcpy(bytes, &v, 8);  // little-endian host (x86-64)
      out.append(bytes, 8);
    }
  return out;
}

}  // namespace ddpnav::fuzz
