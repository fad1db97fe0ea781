#pragma once
// The SITL board (boards/sitl/default.cmake): its module table and boot settings, for the
// executable and for the scenario tests and benchmarks that boot the same image in process.

#include "image/image.hpp"

namespace omnindt::boards {

const BoardDescription &sitl();

}  // namespace omnindt::boards
