# planner: the planning stack, four libraries, each linking only what it uses; arrows point down
# only (planner/README.md; tests/layers checks the includes and the linked libraries):
#   uamp::model     (Eigen)                          model, kinematics, VKC, world state, trajectory,
#                                                    IK, the task and plan types
#   uamp::model_io  (urdfdom, tinyxml2, Assimp, Qhull) URDF import, meshes, hulls, the scene
#   uamp::collision (FCL, Qhull)                     collision world, signed distance, checker
#   uamp::planner   (OMPL, NLopt)                    sampling, optimisation, task planning
# They share the namespace uamp::planner; the include path names the library
# (uamp/model/..., uamp/model_io/..., uamp/collision/..., uamp/planner/...).
# None of them knows JSON, sockets or ODE.
foreach(library symbolic model model_io collision planning)
  add_subdirectory(${library})
endforeach()
