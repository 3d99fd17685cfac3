# uamp::collision: the FCL collision world of a chain and its scene (signed distances with
# witness points and gradients, the allowed-collision matrix; Qhull hulls of flat pieces) and the
# configuration checker the sampler and the optimiser share.
uamp_add_module(collision
  SOURCES
    src/collision_geometry.cpp
    src/collision_world.cpp
    src/collision_query.cpp
    src/collision_narrow.cpp
    src/checker.cpp
  PUBLIC_DEPS uamp::model
  PRIVATE_DEPS Threads::Threads uamp::dep::fcl uamp::dep::qhull)
