#include "mimic/rgbd_gateway/frame_files.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mimic/rgbd_gateway/openpose_json.hpp"

namespace mimic::rgbd_gateway {

Expected<std::vector<FrameFile>> list_frame_files(const std::string& dir, const std::string& suffix) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return fail("cannot read directory '" + dir + "': " + std::strerror(errno));
  std::vector<FrameFile> out;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const auto index = frame_index(std::string_view(name).substr(0, name.size() - suffix.size()));
    if (!index) continue;
    FrameFile f;
    f.path = dir + "/" + name;
    struct stat st {};
    if (stat(f.path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    f.index = *index;
    f.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000LL + st.st_mtim.tv_nsec;
    f.size = static_cast<uint64_t>(st.st_size);
    out.push_back(std::move(f));
  }
  closedir(d);
  std::sort(out.begin(), out.end(), [](const FrameFile& a, const FrameFile& b) {
    return a.index != b.index ? a.index < b.index : a.path < b.path;
  });
  return out;
}

Expected<std::string> read_file(const std::string& path, size_t max_bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail("cannot open '" + path + "': " + std::strerror(errno));
  f.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(f.tellg());
  if (size < 0) return fail("cannot read '" + path + "'");
  if (static_cast<uint64_t>(size) > max_bytes) {
    return fail("'" + path + "' has " + std::to_string(size) + " bytes (limit " + std::to_string(max_bytes) + ")");
  }
  f.seekg(0);
  std::string s(static_cast<size_t>(size), '\0');
  if (!f.read(s.data(), size)) return fail("cannot read '" + path + "'");
  return s;
}

Expected<void> decode_depth_png(const std::string& bytes, const DepthFormat& fmt, msg::DepthImage& out) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) != 0) return fail("not a PNG file");
  cv::Mat img;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    img = cv::imdecode(raw, cv::IMREAD_ANYDEPTH | cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return fail(std::string("PNG decoding failed: ") + e.what());
  }
  if (img.empty()) return fail("PNG cannot be decoded (truncated or corrupt)");
  if (img.type() != CV_16UC1) {
    return fail("PNG is not 16-bit single channel (OpenCV type " + std::to_string(img.type()) + ")");
  }
  out.width(static_cast<uint32_t>(img.cols));
  out.height(static_cast<uint32_t>(img.rows));
  out.step(static_cast<uint32_t>(img.cols * 2));
  out.encoding("16UC1");
  out.depth_unit_m(fmt.depth_unit_m);
  msg::CameraIntrinsics k = fmt.intrinsics;
  if (k.width() == 0 || k.height() == 0) {
    k.width(out.width());
    k.height(out.height());
  }
  out.intrinsics(k);
  out.data().resize(static_cast<size_t>(img.cols) * static_cast<size_t>(img.rows) * 2);
  for (int y = 0; y < img.rows; ++y) {
    const auto* row = img.ptr<uint16_t>(y);
    uint8_t* dst = out.data().data() + static_cast<size_t>(y) * out.step();
    for (int x = 0; x < img.cols; ++x) {
      dst[2 * x] = static_cast<uint8_t>(row[x] & 0xff);  // 16UC1 on the wire is little endian
      dst[2 * x + 1] = static_cast<uint8_t>(row[x] >> 8);
    }
  }
  return {};
}

Expected<void> write_depth_png(const std::string& path, const msg::DepthImage& img) {
  if (img.encoding() != "16UC1" || img.data().size() < static_cast<size_t>(img.step()) * img.height()) {
    return fail("not a 16UC1 image");
  }
  cv::Mat m(static_cast<int>(img.height()), static_cast<int>(img.width()), CV_16UC1);
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* src = img.data().data() + static_cast<size_t>(y) * img.step();
    auto* row = m.ptr<uint16_t>(y);
    for (int x = 0; x < m.cols; ++x) row[x] = static_cast<uint16_t>(src[2 * x] | (src[2 * x + 1] << 8));
  }
  try {
    if (!cv::imwrite(path, m)) return fail("cannot write '" + path + "'");
  } catch (const cv::Exception& e) {
    return fail(std::string("cannot write PNG: ") + e.what());
  }
  return {};
}

Expected<void> DirectoryFollower::skip_existing() {
  auto files = list_frame_files(dir_, suffix_);
  if (!files) return fail(files.error().message);
  if (!files->empty()) last_ = files->back().index;
  return {};
}

Expected<std::vector<FrameFile>> DirectoryFollower::poll() {
  auto files = list_frame_files(dir_, suffix_);
  if (!files) return fail(files.error().message);
  std::vector<FrameFile> out;
  for (auto& f : *files) {
    if (last_ && f.index <= *last_) continue;
    if (!out.empty() && out.back().index == f.index) continue;  // two files, one frame: the first
    out.push_back(std::move(f));
  }
  return out;
}

bool DirectoryFollower::retry(const FrameFile& f, int64_t now_ns) {
  if (!first_failure_ || first_failure_->first != f.index) first_failure_ = {f.index, now_ns};
  if (now_ns - first_failure_->second < settle_ns_) return true;
  done(f);
  return false;
}

}  // namespace mimic::rgbd_gateway
