#pragma once
// janssen::md umbrella header.
#include "janssen/md/contact.hpp"
#include "janssen/md/contact_geometry.hpp"
#include "janssen/md/contact_laws.hpp"
#include "janssen/md/material.hpp"
#include "janssen/md/options.hpp"
#include "janssen/md/particles.hpp"
#include "janssen/md/random_streams.hpp"
#include "janssen/md/system.hpp"
#include "janssen/md/walls.hpp"
