#pragma once
/// \file The HMPS kernel passes, one header each: stress.hpp (deformation gradient, stress),
/// forces.hpp (force, fused time step), tangent.hpp (K du, K_G du), fields.hpp (output fields).

#include "fields.hpp"
#include "forces.hpp"
#include "stress.hpp"
#include "tangent.hpp"
