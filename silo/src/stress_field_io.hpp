#pragma once
// The /stress_field group of profiles.h5 (docs/hdf5.md); private to janssen::md (used by state_io.cpp).
#include <string>

#include "janssen/silo/stress_field.hpp"

#include "h5.hpp"

namespace janssen::silo::detail {

void write_stress_field(h5::File& f, const StressFieldProfile& p);
// Throws std::runtime_error naming the file and the object for missing or inconsistent datasets.
StressFieldProfile read_stress_field(const h5::File& f);

}  // namespace janssen::silo::detail
