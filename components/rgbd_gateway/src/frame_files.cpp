#include "mimic/rgbd_gateway/frame_files.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "mimic/core/png.hpp"
#include "mimic/rgbd_gateway/openpose_json.hpp"

namespace mimic::rgbd_gateway {

Expected<std::vector<FrameFile>> list_frame_files(const std::string& dir,
                                                  const std::string& suffix) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return fail("cannot read directory '" + dir + "': " + std::strerror(errno));
  std::vector<FrameFile> out;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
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
    return fail("'" + path + "' has " + std::to_string(size) + " bytes (limit " +
                std::to_string(max_bytes) + ")");
  }
  f.seekg(0);
  std::string s(static_cast<size_t>(size), '\0');
  if (!f.read(s.data(), size)) return fail("cannot read '" + path + "'");
  return s;
}

Expected<void> decode_depth_png(const std::string& bytes, const DepthFormat& fmt,
                                msg::DepthImage& out) {
  auto img = png::decode(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  if (!img) return fail(img.error().message);
  if (img->channels != 1 || img->bit_depth != 16) {
    return fail("PNG is not 16-bit single channel (" + std::to_string(img->bit_depth) + "-bit, " +
                std::to_string(img->channels) + " channel" + (img->channels == 1 ? "" : "s") + ")");
  }
  out.width(static_cast<uint32_t>(img->width));
  out.height(static_cast<uint32_t>(img->height));
  out.step(static_cast<uint32_t>(img->width * 2));
  out.encoding("16UC1");
  out.depth_unit_m(fmt.depth_unit_m);
  msg::CameraIntrinsics k = fmt.intrinsics;
  if (k.width() == 0 || k.height() == 0) {
    k.width(out.width());
    k.height(out.height());
  }
  out.intrinsics(k);
  // 16UC1 on the wire is little endian; png::decode gives host order
  out.data().resize(img->pixels.size());
  const size_t n = img->pixels.size() / 2;
  for (size_t i = 0; i < n; ++i) {
    uint16_t v;
    std::memcpy(&v, img->pixels.data() + 2 * i, 2);
    out.data()[2 * i] = static_cast<uint8_t>(v & 0xff);
    out.data()[2 * i + 1] = static_cast<uint8_t>(v >> 8);
  }
  return {};
}

Expected<void> write_depth_png(const std::string& path, const msg::DepthImage& img) {
  if (img.encoding() != "16UC1" || img.width() == 0 || img.height() == 0 ||
      img.step() < img.width() * 2 ||
      img.data().size() < static_cast<size_t>(img.step()) * img.height()) {
    return fail("not a 16UC1 image");
  }
  std::vector<uint16_t> px(static_cast<size_t>(img.width()) * img.height());
  for (uint32_t y = 0; y < img.height(); ++y) {
    const uint8_t* src = img.data().data() + static_cast<size_t>(y) * img.step();
    for (uint32_t x = 0; x < img.width(); ++x)
      px[static_cast<size_t>(y) * img.width() + x] =
          static_cast<uint16_t>(src[2 * x] | (src[2 * x + 1] << 8));
  }
  const png::ImageView v{reinterpret_cast<const uint8_t*>(px.data()),
                         static_cast<int>(img.width()),
                         static_cast<int>(img.height()),
                         static_cast<size_t>(img.width()) * 2,
                         1,
                         16};
  return png::write_file(path, v);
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
