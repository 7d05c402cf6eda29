add_library(hvss_deformation penalty_contact.cc penalty_deformation.cc make_deformation.cc)
    target_include_directories(hvss_deformation PUBLIC ${PROJECT_SOURCE_DIR})
        target_link_libraries(hvss_deformation PUBLIC hvss_tissue hvss_collision hvss_scene)
target_sources(hvss_deformation PRIVATE sphere_penetration.cc contact_surface.cc)
