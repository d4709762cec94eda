// dE/dt along the motion from the energy kernel, for the energy-balance
// tests: the library's (biodyn/check.hpp, which biodyn check uses too).
#pragma once

#include "biodyn/check.hpp"

namespace biodyn::test {

using biodyn::energy_rate;

}  // namespace biodyn::test
