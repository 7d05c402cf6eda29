add_library(hvss_deformation penalty_contact.cc penalty_deformation.cc make_deformation.cc
    contact_loads.cc)
    target_include_directories(hvss_deformation PUBLIC ${PROJECT_SOURCE_DIR})
        target_link_libraries(hvss_deformation PUBLIC hvss_tissue hvss_collision hvss_scene)
target_sources(hvss_deformation PRIVATE inserted_springs.cc insert_spring_deformation.cc)
target_sources(hvss_deformation PRIVATE sphere_penetration.cc contact_surface.cc)
