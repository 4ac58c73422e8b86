// Internal helpers shared by the world loaders (text, Gazebo SDF, NPY): field splitting, strict
// number parsing and file-name conventions. Not part of the sim module's public interface.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/world.hpp"

namespace ddpnav::detail {

std::vector<std::string_view> split_fields(std::string_view line);
/// Whole-field parses: trailing characters or non-finite values fail.
bool parse_double(std::string_view s, double& out);
bool parse_int(std::string_view s, int& out);
/// N from PREFIX N EXTENSION (e.g. world_12.txt); throws WorldError naming the file otherwise.
int index_from_filename(const std::string& file, const std::string& prefix, const std::string& extension);
/// All lines of a text file; throws WorldError if it is missing or unreadable.
std::vector<std::string> read_lines(const std::string& file);
bool is_blank_or_comment(std::string_view line);
/// Kind of a BARN cylinder from where it stands (the Gazebo files only tell it by colour).
CylinderKind kind_from_position(Vec2 center);

}  // namespace ddpnav::detail
