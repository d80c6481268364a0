semap_module(crf
  SOURCES alpha_expansion.cc energy.cc
  PUBLIC_DEPS semap::core
  PRIVATE_DEPS PkgConfig::MAXFLOW)
