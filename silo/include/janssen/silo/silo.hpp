#pragma once
// janssen::silo umbrella header: the drip filling, its measurements and its HDF5 files.
#include "janssen/silo/measure.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/state_io.hpp"
