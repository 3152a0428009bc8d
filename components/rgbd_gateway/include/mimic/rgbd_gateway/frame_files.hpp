#pragma once
// Per-frame files on disk (OpenPose JSON, 16-bit depth PNG): listing by frame number, reading,
// decoding, and the follower that picks up files as they appear.
//
// Frame number -> stamp policy (docs/pose_estimation.md):
//   index (default): a keypoints file and a depth file with the same frame number are one frame
//     and get one source stamp: in replay, the wall clock when that frame is published; when
//     following a live directory, the wall clock when the first of the two files was seen.
//   mtime: each file is stamped with its modification time (sources that number their files
//     independently); the pose estimator then pairs them within its match tolerance.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::rgbd_gateway {

struct FrameFile {
  std::string path;
  int64_t index = 0;     // frame number from the name (openpose_json.hpp: frame_index)
  int64_t mtime_ns = 0;  // modification time, CLOCK_REALTIME ns
  uint64_t size = 0;
};

// Regular files in dir whose name ends with suffix and holds a frame number, by frame number
// (ties by name). An error when the directory cannot be read.
Expected<std::vector<FrameFile>> list_frame_files(const std::string& dir,
                                                  const std::string& suffix);

// The whole file, at most max_bytes (larger is an error).
Expected<std::string> read_file(const std::string& path, size_t max_bytes);

struct DepthFormat {
  msg::CameraIntrinsics intrinsics;  // width/height 0: the image's size
  float depth_unit_m = 0.001f;
};

// Decodes a 16-bit single-channel PNG (bytes of the file) into a 16UC1 DepthImage.
Expected<void> decode_depth_png(const std::string& bytes, const DepthFormat& fmt,
                                msg::DepthImage& out);

// Writes a 16UC1 image as a 16-bit PNG (tests, recording tools).
Expected<void> write_depth_png(const std::string& path, const msg::DepthImage& img);

// Follows a directory that a producer writes into: each poll returns the files with a frame
// number above the last one returned, in order. A file that cannot be used yet (still being
// written) is retried until it is `settle_ns` old; the caller reports it with `retry()` or
// `done()`.
class DirectoryFollower {
 public:
  DirectoryFollower(std::string dir, std::string suffix, int64_t settle_ns)
      : dir_(std::move(dir)), suffix_(std::move(suffix)), settle_ns_(settle_ns) {}
  // Starts after the newest file present now (live: do not replay old frames).
  Expected<void> skip_existing();
  // Files newer than the last done() one, in frame order (one file per frame number). The caller
  // handles them in order and stops at one it retries, so the order is kept.
  Expected<std::vector<FrameFile>> poll();
  // The file could not be used: true = try again at the next poll; false = give up (too old).
  bool retry(const FrameFile& f, int64_t now_ns);
  void done(const FrameFile& f) {
    last_ = f.index;
    first_failure_.reset();
  }
  std::optional<int64_t> last_index() const { return last_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string suffix_;
  int64_t settle_ns_;
  std::optional<int64_t> last_;
  std::optional<std::pair<int64_t, int64_t>> first_failure_;  // index, when first failed
};

}  // namespace mimic::rgbd_gateway
