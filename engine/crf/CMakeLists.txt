semap_module(crf
  SOURCES alpha_expansion.cc coarsen.cc energy.cc tree_bp.cc
  PUBLIC_DEPS semap::core
  PRIVATE_DEPS PkgConfig::MAXFLOW)
