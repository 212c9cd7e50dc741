#pragma once
// HDF5 files of a silo filling (schema in docs/hdf5.md):
//   filling.h5  - the complete state (particles with velocities, spins and last forces, every contact
//                 record with its spring and last lambda), the fill progress, the scene text, the
//                 material and fill parameters and provenance. Written atomically (temporary file
//                 beside the target, then rename), so a checkpoint is never half-written.
//   profiles.h5 - the measurements: wall contacts, cross-sections, Love-Weber slabs, scalars, and
//                 their dimensionless form.
// Errors (unreadable file, missing dataset, inconsistent lengths) throw std::runtime_error naming
// the file and the object.
#include <cstdint>
#include <optional>
#include <string>

#include "janssen/md/material.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/stress_field.hpp"
#include "janssen/md/system.hpp"

namespace janssen::silo {

struct Provenance {
  std::string program_version;   // e.g. "janssen 0.1.0"
  std::uint64_t seed = 0;
  int threads = 1;
  double wall_time_seconds = 0;  // accumulated over all resumed runs
  std::string created_utc;       // ISO 8601, set by the writer when empty
  std::string command_line;
};

struct FillingRecord {
  md::State state;
  FillProgress progress;
  SiloFillOptions fill;          // as used (also recoverable from scene_text by the CLI)
  md::Material material;
  md::Options engine;            // the engine's readings (normal law, integrator, ...; time step and threads: the fill's)
  std::string scene_text;
  Provenance provenance;
};

// Writes `path` atomically. Throws std::runtime_error on any HDF5 or file-system failure (the
// temporary is removed; an existing `path` is left untouched).
void write_filling(const std::string& path, const FillingRecord& record);
FillingRecord read_filling(const std::string& path);
// The values of a record read from `path` (read_filling reads any values faithfully): valid fill and
// material parameters, finite particle arrays and contact records, a, b, mass, inertia those of the
// fill parameters and material. Throws std::runtime_error naming `path` and the first bad entry.
// `janssen measure` and `janssen fill --resume` call it before building a System (docs/reliability.md).
void validate_filling(const FillingRecord& record, const std::string& path);

struct ProfilesRecord {
  Measurement measurement;
  DimensionlessProfiles dimensionless;
  std::string scene_text;
  Provenance provenance;
  std::string source_filling;   // path of the filling.h5 measured
  std::optional<StressFieldProfile> stress_field;  // /stress_field, when measured
};

// A System at the stored state of a complete filling, to evaluate its contact forces: the record's
// silo walls and material, `engine` with the relaxation time step. No step is meant to be taken, so
// the time-step check is skipped.
md::System system_at_state(const FillingRecord& record, md::Options engine);

void write_profiles(const std::string& path, const ProfilesRecord& record);
// Reads the scalars, the dimensional and the dimensionless tables back.
ProfilesRecord read_profiles(const std::string& path);

}  // namespace janssen::silo
