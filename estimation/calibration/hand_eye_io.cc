#include "estimation/calibration/hand_eye_io.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/SVD>

#include "datasets/number_format.h"

namespace freedog {
namespace {

struct Token {
  std::string text;
  int line = 0;
};

// Whitespace-separated tokens with their 1-based line numbers; `commas` also splits at ','.
// '#' starts a comment when `comments` is set.
std::vector<Token> Tokenize(const std::string& path, bool commas, bool comments) {
  std::ifstream in(path);
  if (!in) throw HandEyeIoError(path + ": cannot open file");
  std::vector<Token> tokens;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (comments) {
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
    }
    if (commas) {
      for (char& c : line) {
        if (c == ',') c = ' ';
      }
    }
    std::istringstream words(line);
    std::string word;
    while (words >> word) tokens.push_back({word, number});
  }
  return tokens;
}

std::string Where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

double ParseNumber(const std::string& path, const Token& token, const std::string& field) {
  double value = 0.0;
  if (!ParseFiniteDouble(token.text, &value)) {
    throw HandEyeIoError(Where(path, token.line) + ": " + field + ": '" + token.text +
                         "' is not a finite number");
  }
  return value;
}

// A rotation read from a file: orthonormal within 1e-3, then projected onto SO(3).
Eigen::Quaterniond CheckedRotation(const Eigen::Matrix3d& R, const std::string& where) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(error < 1e-3) || R.determinant() < 0) {
    std::ostringstream text;
    text << where << ": rotation is not orthonormal (|RᵀR − I| = " << error << ", det " << R.determinant()
         << ")";
    throw HandEyeIoError(text.str());
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::Quaterniond(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose())).normalized();
}

// The count at the start of a Tabb file.
int ReadCount(const std::string& path, const std::vector<Token>& tokens) {
  if (tokens.empty()) throw HandEyeIoError(path + ": empty file (expected the number of poses first)");
  int64_t count = 0;
  if (!ParseInt64(tokens[0].text, &count) || count < 0 || count > 1000000) {
    throw HandEyeIoError(Where(path, tokens[0].line) + ": count: '" + tokens[0].text +
                         "' is not a non-negative number of poses");
  }
  return static_cast<int>(count);
}

// A 4×4 from tokens[*next ...], millimetres to metres.
Rigid3d ReadMatrix4(const std::string& path, const std::vector<Token>& tokens, size_t* next,
                    const std::string& name) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const std::string field = name + " row " + std::to_string(r + 1) + " column " + std::to_string(c + 1);
      if (*next >= tokens.size()) {
        throw HandEyeIoError(path + ": file ends inside " + name + " (missing " + field + ")");
      }
      M(r, c) = ParseNumber(path, tokens[*next], field);
      ++*next;
    }
  }
  const int last_line = tokens[*next - 1].line;
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
    throw HandEyeIoError(Where(path, last_line) + ": " + name + ": bottom row is not 0 0 0 1");
  }
  const Eigen::Quaterniond q = CheckedRotation(M.topLeftCorner<3, 3>(), Where(path, last_line) + ": " + name);
  return Rigid3d(q, Eigen::Vector3d(M.topRightCorner<3, 1>() * 1e-3));
}

}  // namespace

std::vector<KeyedPose> ReadPoseList(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HandEyeIoError(path + ": cannot open file");
  static const char* kFields[8] = {"stop", "px", "py", "pz", "qw", "qx", "qy", "qz"};
  std::vector<KeyedPose> poses;
  std::map<int64_t, int> seen;  // key -> line
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    for (char& c : line) {
      if (c == ',') c = ' ';
    }
    std::istringstream words(line);
    std::vector<std::string> fields;
    std::string word;
    while (words >> word) fields.push_back(word);
    if (fields.empty()) continue;
    if (fields.size() != 8) {
      throw HandEyeIoError(Where(path, number) + ": " + std::to_string(fields.size()) +
                           " fields, expected 8: stop px py pz qw qx qy qz");
    }
    KeyedPose pose;
    if (!ParseInt64(fields[0], &pose.key)) {
      throw HandEyeIoError(Where(path, number) + ": stop: '" + fields[0] + "' is not an integer");
    }
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = ParseNumber(path, {fields[i + 1], number}, kFields[i + 1]);
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw HandEyeIoError(Where(path, number) + ": qw qx qy qz: not a unit quaternion (norm " +
                           std::to_string(q.norm()) + ")");
    }
    pose.pose = Rigid3d(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
    const auto [it, inserted] = seen.emplace(pose.key, number);
    if (!inserted) {
      throw HandEyeIoError(Where(path, number) + ": stop: " + fields[0] + " already listed on line " +
                           std::to_string(it->second));
    }
    poses.push_back(pose);
  }
  return poses;
}

void WritePoseList(const std::string& path, const std::vector<KeyedPose>& poses, const std::string& comment) {
  std::ofstream out(path);
  if (!out) throw HandEyeIoError(path + ": cannot write file");
  if (!comment.empty()) out << "# " << comment << "\n";
  out << "# stop px py pz qw qx qy qz\n";
  for (const KeyedPose& p : poses) {
    out << p.key;
    for (double v :
         {p.pose.t.x(), p.pose.t.y(), p.pose.t.z(), p.pose.q.w(), p.pose.q.x(), p.pose.q.y(), p.pose.q.z()}) {
      out << ' ' << FormatDouble(v);
    }
    out << '\n';
  }
  if (!out) throw HandEyeIoError(path + ": write failed");
}

void PairPoseLists(const std::vector<KeyedPose>& first, const std::string& first_name,
                   const std::vector<KeyedPose>& second, const std::string& second_name,
                   std::vector<Rigid3d>* first_poses, std::vector<Rigid3d>* second_poses,
                   std::vector<int64_t>* keys) {
  std::map<int64_t, Rigid3d> by_key;
  for (const KeyedPose& p : second) by_key.emplace(p.key, p.pose);
  first_poses->clear();
  second_poses->clear();
  if (keys) keys->clear();
  for (const KeyedPose& p : first) {
    const auto it = by_key.find(p.key);
    if (it == by_key.end()) {
      throw HandEyeIoError("stop " + std::to_string(p.key) + " is in " + first_name + " but not in " +
                           second_name);
    }
    first_poses->push_back(p.pose);
    second_poses->push_back(it->second);
    if (keys) keys->push_back(p.key);
    by_key.erase(it);
  }
  if (!by_key.empty()) {
    throw HandEyeIoError("stop " + std::to_string(by_key.begin()->first) + " is in " + second_name +
                         " but not in " + first_name);
  }
}

std::vector<Rigid3d> ReadTabbRobotPoses(const std::string& path) {
  const std::vector<Token> tokens = Tokenize(path, false, false);
  const int count = ReadCount(path, tokens);
  size_t next = 1;
  std::vector<Rigid3d> poses;
  for (int k = 0; k < count; ++k) {
    if (next >= tokens.size()) {
      throw HandEyeIoError(path + ": the count says " + std::to_string(count) +
                           " matrices but the file ends after " + std::to_string(k));
    }
    poses.push_back(ReadMatrix4(path, tokens, &next, "matrix " + std::to_string(k + 1)));
  }
  if (next != tokens.size()) {
    throw HandEyeIoError(Where(path, tokens[next].line) + ": '" + tokens[next].text + "' after the " +
                         std::to_string(count) + " matrices the count announced");
  }
  return poses;
}

std::vector<Rigid3d> ReadTabbCameraPoses(const std::string& path, std::vector<std::string>* names) {
  const std::vector<Token> tokens = Tokenize(path, false, false);
  const int count = ReadCount(path, tokens);
  // Group the remaining tokens by line: one image per line.
  std::vector<std::vector<Token>> lines;
  for (size_t i = 1; i < tokens.size(); ++i) {
    if (lines.empty() || lines.back().front().line != tokens[i].line) lines.emplace_back();
    lines.back().push_back(tokens[i]);
  }
  if (static_cast<int>(lines.size()) != count) {
    throw HandEyeIoError(path + ": the count (line " + std::to_string(tokens[0].line) + ") says " +
                         std::to_string(count) + " images but " + std::to_string(lines.size()) +
                         " lines follow");
  }
  static const char* kMatrix[3] = {"K", "R", "t"};
  std::vector<Rigid3d> poses;
  if (names) names->clear();
  for (const std::vector<Token>& fields : lines) {
    const int line = fields.front().line;
    if (fields.size() != 30) {
      throw HandEyeIoError(Where(path, line) + ": " + std::to_string(fields.size()) +
                           " fields, expected 30: name, K (9), R (9), t (3), distortion (8)");
    }
    double v[29];
    for (int i = 0; i < 29; ++i) {
      std::string field;
      if (i < 18) {
        field = std::string(kMatrix[i / 9]) + "(" + std::to_string((i % 9) / 3 + 1) + "," +
                std::to_string(i % 3 + 1) + ")";
      } else if (i < 21) {
        field = "t(" + std::to_string(i - 17) + ")";
      } else {
        field = "distortion " + std::to_string(i - 20);
      }
      v[i] = ParseNumber(path, fields[i + 1], field);
    }
    Eigen::Matrix3d R;
    R << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    const Eigen::Quaterniond q = CheckedRotation(R, Where(path, line) + ": R of " + fields[0].text);
    poses.push_back(Rigid3d(q, Eigen::Vector3d(v[18], v[19], v[20]) * 1e-3));
    if (names) names->push_back(fields[0].text);
  }
  return poses;
}

void ReadTabbTransformations(const std::string& path, Rigid3d* X, Rigid3d* Z) {
  const std::vector<Token> tokens = Tokenize(path, false, false);
  size_t next = 0;
  if (next >= tokens.size() || tokens[next].text != "X") throw HandEyeIoError(path + ": expected 'X' first");
  ++next;
  *X = ReadMatrix4(path, tokens, &next, "X");
  if (next >= tokens.size() || tokens[next].text != "Z") {
    throw HandEyeIoError(path + ": expected 'Z' after the X matrix");
  }
  const int z_line = tokens[next].line;
  ++next;
  if (next < tokens.size() && tokens[next].line == z_line) ++next;  // "Z 0": the camera index
  *Z = ReadMatrix4(path, tokens, &next, "Z");
}

}  // namespace freedog
