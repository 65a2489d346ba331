// The coloured-band fiducial of §5.4.1: a row of rectangular bands printed in red, green or
// blue on a light backing, with gaps between them; the order of the colours is the marker's
// identity ("different orderings of these colours could represent different markers"), and
// the known band sizes give the 3-D corner positions PnP needs (§5.4.2). A library lists the
// markers with the pose of the object each one is fixed to (T_marker_object).
//
// Marker frame M: origin at the centre of the band row, x along the row from the first band
// to the last, y up across the bands, z out of the printed face towards the viewer; band i
// is centred on the x axis. Its corners are listed top-left, top-right, bottom-right,
// bottom-left as seen from the front (+z), i.e. (-w/2, +h/2), (+w/2, +h/2), (+w/2, -h/2),
// (-w/2, -h/2) about the band centre — 4 per band, band after band.
//
// A row read backwards is what the marker shows upside down, so a library never holds a
// colour order together with its reverse, nor a palindrome (its 180-degree rotation would
// be indistinguishable).
#ifndef FREEDOG_VISION_COLOR_BAND_MARKER_H_
#define FREEDOG_VISION_COLOR_BAND_MARKER_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace YAML {
class Emitter;
class Node;
}  // namespace YAML

namespace freedog {

enum class BandColor { kRed = 0, kGreen = 1, kBlue = 2 };

// 'R', 'G', 'B'.
char BandColorLetter(BandColor color);

struct ColorBand {
  BandColor color = BandColor::kRed;
  double width = 0.03;   // along x of M [m]
  double height = 0.09;  // along y of M [m]
};

struct ColorBandMarker {
  int id = 0;
  std::vector<ColorBand> bands;
  double gap = 0.03;  // free space between neighbouring bands [m]
  // The object the marker is fixed to, in the marker frame (§5.4.2:
  // T_c_object = T_c_marker * T_marker_object).
  Rigid3d T_marker_object;

  // Colour letters in band order, e.g. "RGB".
  std::string ColorOrder() const;
  // Total length of the row along x [m].
  double Length() const;
  // Centre of band i in M (y = 0).
  double BandCenterX(int band) const;
  // 4 corners per band in M, in the order of the header comment.
  std::vector<Eigen::Vector3d> Corners() const;

  bool IsValid(std::string* error) const;
};

struct ColorBandMarkerLibrary {
  std::vector<ColorBandMarker> markers;

  // The marker with this id, or null.
  const ColorBandMarker* FindById(int id) const;
  // The marker whose colour order is `order` read forwards or backwards; `reversed` (may be
  // null) tells which. Null when none matches.
  const ColorBandMarker* FindByColorOrder(const std::string& order, bool* reversed) const;
  // Distinct numbers of bands among the markers, ascending.
  std::vector<int> BandCounts() const;

  // Every marker valid, ids unique, no colour order equal to another's or to another's
  // reverse, no palindromes.
  bool IsValid(std::string* error) const;
};

// Every valid k-band colour order up to reversal (palindromes left out), in lexicographic
// order of the canonical (smaller) reading: the id space of k-band markers (9 for k = 3).
std::vector<std::string> CanonicalColorOrders(int num_bands);

// YAML form:
//   markers:
//     - id: 0
//       colors: RGB                                   # band colours, first to last
//       band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]]   # [width, height] per band [m]
//       gap: 0.03                                     # [m]
//       T_marker_object: {translation: [x, y, z], rotation: [qw, qx, qy, qz]}   # optional
// Parse/Load throw ColorBandLibraryError (a std::runtime_error "<source>:<line>: <key>: <reason>")
// for malformed input, unknown keys and an invalid library.
class ColorBandLibraryError : public std::runtime_error {
 public:
  ColorBandLibraryError(const std::string& source, int line, const std::string& key,
                        const std::string& reason)
      : std::runtime_error(source + ":" + std::to_string(line) + ": " + key + ": " + reason),
        line_(line),
        key_(key),
        reason_(reason) {}

  int line() const { return line_; }  // 1-based, 0 when unknown
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  int line_;
  std::string key_;
  std::string reason_;
};

ColorBandMarkerLibrary ParseColorBandMarkerLibrary(const std::string& yaml_text,
                                                   const std::string& source_name);
// The same from a node already loaded (the map holding `markers:`), for files that embed a
// library (datasets/marker_map.h); `key_prefix` ("color_band_library") starts every key
// path in the errors, and the lines are those of the embedding file.
ColorBandMarkerLibrary ParseColorBandMarkerLibraryNode(const YAML::Node& node, const std::string& source_name,
                                                       const std::string& key_prefix = "");
// Emits the map {markers: [...]}, every number in the shortest text that parses back to the
// same double.
void EmitColorBandMarkerLibrary(YAML::Emitter& out, const ColorBandMarkerLibrary& library);
ColorBandMarkerLibrary LoadColorBandMarkerLibrary(const std::string& path);
std::string ColorBandMarkerLibraryToYaml(const ColorBandMarkerLibrary& library);
void SaveColorBandMarkerLibrary(const ColorBandMarkerLibrary& library, const std::string& path);

}  // namespace freedog

#endif  // FREEDOG_VISION_COLOR_BAND_MARKER_H_
