# freedog::sim_render — the camera renderer of the simulator: a ray caster of the scene
# (textured ground, no-step patches, painted lines, boxes, chessboards, markers) through the
# camera model of freedog::vision. No MuJoCo: it draws what it is given, at a pose it is given.
freedog_add_library(sim_render
  SOURCES
    camera_renderer.cc
    photometric_effects.cc
    render_scene.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    freedog::vision
    Eigen3::Eigen
    ${OpenCV_LIBS}
)
