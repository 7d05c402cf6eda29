# The paper's pipeline, one folder per stage:
#   collision/   preprocessing step: FCL detection + backtracking (Algorithm I)
#   deformation/ deformation step (penalty | contact surface | insert spring)
#   response/    force-feedback step (penalty | deformable model | insert spring)
# plus the tissue model it deforms, the scene it runs and the loop that drives it.
add_subdirectory(tissue)
add_subdirectory(collision)
add_subdirectory(scene)
add_subdirectory(deformation)
add_subdirectory(response)
add_subdirectory(loop)
add_subdirectory(session)
add_subdirectory(network)
add_subdirectory(app)
