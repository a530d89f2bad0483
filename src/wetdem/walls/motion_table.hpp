// A wall's motion from a table of times (`motion_table` in a [[wall]]; walls/wall_motion.hpp,
// MotionTable, interpolates it): a CSV file whose header names the columns
//   time,x,y,z            the displacement from the wall's place [s, m]
//   time,x,y,z,angle      and the angle turned about motion_axis [deg] (meshes only)
// one row per time, times strictly increasing, at least two rows; '#' starts a comment line.
// What EDEM and Rocky read as a motion table (a measured stroke, a gate's opening curve).
#pragma once

#include <string>

#include "wetdem/walls/wall_motion.hpp"

namespace wetdem {

// Reads and checks the table; throws InputError naming the file, the line and the value (a
// missing file, an unknown header, a row of the wrong width, a field that is no finite number,
// a time not after the one before, fewer than two rows).
MotionTable read_motion_table(const std::string& path);

}  // namespace wetdem
