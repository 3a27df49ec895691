// corrupt_to_nan(msg): every floating-point field of an auvsil LCM message set to NaN
// (generated from lcmtypes/*.lcm at configure time), for the "corrupt" channel fault.
#pragma once

#include "auvsil/corrupt_gen.hpp"
