// A downstream use of janssen::silo from the installed tree: a 3-disk drip filling written to an
// HDF5 filling file and read back (argv[1]: the file).
#include <cstdio>

#include "janssen/silo/silo.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  janssen::silo::SiloFillOptions o;
  o.half_width = 0.04;
  o.particles = 3;
  o.relax_max_time = 0.5;
  janssen::silo::SiloFill fill(o, janssen::md::Material{}, janssen::md::Options{});
  fill.run();
  janssen::silo::FillingRecord rec;
  rec.state = fill.state();
  rec.progress = fill.progress();
  rec.fill = o;
  janssen::silo::write_filling(argv[1], rec);
  const janssen::silo::FillingRecord back = janssen::silo::read_filling(argv[1]);
  std::printf("silo consumer: %zu particles written and read back\n", back.state.particles.size());
  return back.state.particles.size() == 3 && back.state.particles.x == rec.state.particles.x ? 0 : 1;
}
