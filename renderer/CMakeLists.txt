add_library(mcnr_renderer
    animation.cpp
    camera.cpp
    embree_scene.cpp
    integrator.cpp
    lights.cpp
    microfacet.cpp
    scene.cpp
    scene_json.cpp
    wood.cpp)
target_include_directories(mcnr_renderer PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mcnr_renderer PUBLIC mcnr_denoise embree glm::glm TBB::tbb nlohmann_json::nlohmann_json)
