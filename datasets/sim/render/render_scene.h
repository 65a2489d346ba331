// The scene the camera renderer draws (camera_renderer.h): a world of planar pieces, which is
// what the thesis' experiments look at (§5.3: a flat terrain board with planar obstacles
// painted on it, §5.4: box-shaped obstacles, §5.2.2: a chessboard calibration rig).
//
// Colours are BGR in [0, 255] (OpenCV's channel order), before shading and photometric
// effects. Every surface is Lambertian with one directional light plus ambient light.
#ifndef FREEDOG_DATASETS_SIM_RENDER_RENDER_SCENE_H_
#define FREEDOG_DATASETS_SIM_RENDER_RENDER_SCENE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace freedog {

// The ground: the plane z = height in W, a base colour modulated by a smooth procedural
// noise texture (so that optical flow and the ground mosaic have something to lock on to).
struct RenderGround {
  bool enabled = true;
  double height = 0.0;                                        // z of the plane in W [m]
  Eigen::Vector3d color_bgr = Eigen::Vector3d(90, 120, 130);  // sandy grey-brown
  // Relative brightness variation of the texture (0 = plain colour): the texture multiplies
  // the colour by 1 + amplitude * n, n in [-1, 1].
  double noise_amplitude = 0.25;
  // Wavelength of the coarsest noise octave [m]; a second octave at a quarter of it adds
  // fine grain.
  double noise_scale = 0.08;
  uint64_t noise_seed = 1;
};

// A coloured no-step patch painted on the ground (§5.3.1): a simple polygon in W's x-y
// plane (either winding, at least 3 vertices).
struct RenderGroundPatch {
  std::vector<Eigen::Vector2d> polygon_xy;
  Eigen::Vector3d color_bgr = Eigen::Vector3d(40, 40, 200);  // red
};

// A painted line on the ground (line following, §3.3): a polyline in W's x-y plane with a
// width; every point closer than width/2 to the polyline takes the line's colour.
struct RenderPaintedLine {
  std::vector<Eigen::Vector2d> points_xy;
  double width = 0.02;  // [m]
  Eigen::Vector3d color_bgr = Eigen::Vector3d(240, 240, 240);
};

// A box obstacle: its centre and orientation T_w_box, edge lengths along the box's axes.
// Faces are textured quads with the same noise texture as the ground (in face coordinates).
struct RenderBox {
  Rigid3d T_w_box;
  Eigen::Vector3d size = Eigen::Vector3d(0.1, 0.1, 0.1);  // [m]
  Eigen::Vector3d color_bgr = Eigen::Vector3d(60, 140, 60);
  double noise_amplitude = 0.15;
  double noise_scale = 0.03;  // [m]
};

// A chessboard calibration rig (§5.2.2). Board frame as in vision/chessboard_detector.h:
// origin at the first inner corner, x along the `cols` inner corners of a row, y along the
// `rows` corners of a column, z the board normal; the printed face is the plane z = 0, seen
// from either side. The squares are surrounded by a white border (OpenCV's detector needs a
// light quiet zone around the outer squares). Square (i, j) with i in [0, cols], j in
// [0, rows] spans x in [(i-1) s, i s], y in [(j-1) s, j s] and is dark when i + j is even.
struct RenderChessboard {
  int cols = 9;                // inner corners along x
  int rows = 6;                // inner corners along y
  double square_size = 0.025;  // [m]
  double border = 0.02;        // white margin around the squares [m]
  Rigid3d T_w_board;
  Eigen::Vector3d dark_bgr = Eigen::Vector3d(25, 25, 25);
  Eigen::Vector3d light_bgr = Eigen::Vector3d(235, 235, 235);

  // Inner corner (c, r), c in [0, cols), r in [0, rows), in the board frame.
  Eigen::Vector3d Corner(int c, int r) const {
    return Eigen::Vector3d(c * square_size, r * square_size, 0.0);
  }
  // All inner corners, row by row (OpenCV's order), in the board frame.
  std::vector<Eigen::Vector3d> Corners() const;
};

// A flat painted plate: a printed marker (§5.4.1 coloured bands, or an AprilTag) glued on
// a box face or standing free. Plate frame P: the plate is the rectangle [-width/2, width/2]
// x [-height/2, height/2] of the plane z = 0, seen from either side. Rectangles are painted
// over the plate colour, later ones over earlier ones; their edges are exact (the renderer's
// supersampling gives the anti-aliased partial coverage corner refinement relies on).
struct RenderPaintedRect {
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero();  // in P [m]
  Eigen::Vector2d max_xy = Eigen::Vector2d::Zero();
  Eigen::Vector3d color_bgr = Eigen::Vector3d(25, 25, 25);
};

struct RenderPlate {
  Rigid3d T_w_plate;
  double width = 0.1;                                          // along x of P [m]
  double height = 0.1;                                         // along y of P [m]
  Eigen::Vector3d color_bgr = Eigen::Vector3d(235, 235, 235);  // white paper
  std::vector<RenderPaintedRect> rects;
};

struct RenderScene {
  RenderGround ground;
  std::vector<RenderGroundPatch> patches;
  std::vector<RenderPaintedLine> lines;
  std::vector<RenderBox> boxes;
  std::vector<RenderChessboard> chessboards;
  std::vector<RenderPlate> plates;
  // What a ray that hits nothing sees.
  Eigen::Vector3d background_bgr = Eigen::Vector3d(200, 180, 160);
  // Direction towards the light in W (normalised when used), and the share of ambient
  // light: shade = ambient + (1 - ambient) * max(0, n . l).
  Eigen::Vector3d light_direction_w = Eigen::Vector3d(0.3, 0.2, 1.0);
  double ambient = 0.6;

  bool IsValid(std::string* error) const;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_RENDER_RENDER_SCENE_H_
