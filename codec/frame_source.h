// Frame sources: turn what a user types (a directory, a glob, a printf pattern, a list of
// files) into the ordered list of frame files of an animation cache.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace mc {

// Natural ("human") order: runs of digits compare by value, so "frame_2" < "frame_10";
// everything else compares byte by byte. Ties in value ("01" vs "1") fall back to plain
// byte order so that the order is total.
bool natural_less(std::string_view a, std::string_view b);

// Whether `path` ends in a mesh extension read_mesh knows (.obj .ply .stl .gltf .glb, any case).
bool has_mesh_extension(std::string_view path);

// Expands user inputs to an ordered list of frame files. Each input is, in this order of
// precedence:
//  - an existing regular file: kept as is (several files stay in the given order);
//  - an existing directory: its regular files with a mesh extension, in natural order;
//  - a printf pattern with one %d / %Nd / %0Nd ("frame_%04d.obj"): indices from the first
//    existing of 0 and 1, counting up until the first missing file;
//  - a glob ("frames/*.obj", POSIX glob(3)): matching regular files, in natural order.
// An input that matches nothing is an error naming it: kIoError for a path that does not
// exist and for an empty directory, glob or pattern (the tools report these as bad input,
// exit code 2); kInvalidArgument for no inputs or a malformed pattern (usage, exit code 1).
StatusOr<std::vector<std::string>> expand_frame_inputs(const std::vector<std::string>& inputs);

}  // namespace mc
