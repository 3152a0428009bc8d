#pragma once
// mimic_replay: real human motion (CMU BVH) or a recorded MVN session into the pipeline.
//   mode play, BVH:     each frame as an MVN quaternion datagram stream over UDP (source "mvn")
//                       and/or as a 3D skeleton on operator/skeleton (source "skeleton")
//   mode play, capture: the datagrams of a capture file, bit-exact, with their recorded timing
//   mode record:        every datagram arriving on a UDP port into a capture file
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "body.h"
#include "mimic/core/runtime.hpp"
#include "mimic/motion/body_model.hpp"
#include "mimic/mvn_gateway/encoder.hpp"
#include "mimic/mvn_gateway/udp.hpp"
#include "mimic/replay/capture.hpp"

namespace mimic::replay {

class ReplayNode {
 public:
  static constexpr const char* kName = "mimic_replay";
  static constexpr const char* kDescription =
      "mimic_replay: plays a BVH recording as an Xsens MVN stream (UDP) and/or operator/skeleton, "
      "records raw MVN datagrams from a UDP port into a capture file, and replays captures "
      "bit-exact.";

  struct Config {
    std::string mode = "play";
    std::string bvh_file = "/usr/share/assimp/models/BVH/01_01.bvh";
    std::string capture_file;
    std::vector<std::string> sources{"mvn"};
    double speed = 1.0;
    bool loop = false;
    int start_frame = 0;
    int end_frame = -1;
    std::string destination_address = "127.0.0.1";
    int destination_port = 9763;
    int character_id = 0;
    int max_datagram_bytes = 1472;
    std::string position_unit = "m";
    std::string skeleton_topic = "operator/skeleton";
    double wait_for_readers_s = 0;
    double end_linger_s = 0.5;
    std::string record_bind_address = "127.0.0.1";
    int record_port = 9763;
    int record_count = 0;
    double record_duration_s = 0;
    int receive_buffer_bytes = 4 << 20;
    template <class V>
    void visit(V& v) {
      v("mode", mode,
        "play: BVH (or capture_file) -> outputs; record: UDP datagrams -> capture_file",
        config::OneOf{{"play", "record"}});
      v("bvh_file", bvh_file,
        "BVH recording to play (CMU skeleton, e.g. Debian assimp-testmodels)");
      v("capture_file", capture_file,
        "play: replay this capture (bit-exact) instead of the BVH; record: write here");
      v("sources", sources,
        "what to make of the BVH: mvn (MVN UDP stream), skeleton (operator/skeleton, MVN_23); "
        "rgbd_camera is reserved for the virtual camera (components/pose_estimator)");
      v("speed", speed, "playback speed factor (1 = real time, 2 = twice as fast)",
        config::Range{0.01, 1000});
      v("loop", loop,
        "start over at start_frame after end_frame (sample counters keep counting up)");
      v("start_frame", start_frame, "first BVH frame played", config::Range{0, 1e9});
      v("end_frame", end_frame, "last BVH frame played, inclusive (-1 = the last frame)",
        config::Range{-1, 1e9});
      v("destination_address", destination_address, "IPv4 address the MVN datagrams are sent to");
      v("destination_port", destination_port, "UDP port the MVN datagrams are sent to",
        config::Range{1, 65535});
      v("character_id", character_id, "MVN character (avatar) id in the datagrams",
        config::Range{0, 255});
      v("max_datagram_bytes", max_datagram_bytes,
        "split a sample into several datagrams above this size (760 = one 23-segment datagram)",
        config::Range{56, 65507});
      v("position_unit", position_unit,
        "unit of the streamed positions (m, as MVN sends in practice, or cm)",
        config::OneOf{{"m", "cm"}});
      v("skeleton_topic", skeleton_topic,
        "topic of the skeleton source (Skeleton, QoS sensor_stream)");
      v("wait_for_readers_s", wait_for_readers_s,
        "skeleton source: wait up to this for a reader before playing", config::Range{0, 600});
      v("end_linger_s", end_linger_s,
        "skeleton source: after the last frame, keep the DDS participant this long before exiting, "
        "so that "
        "readers get the last best-effort samples (Fast DDS drops a sample whose writer's "
        "participant is gone "
        "before the reader took it from shared memory)",
        config::Range{0, 60});
      v("record_bind_address", record_bind_address, "record: IPv4 address to receive on");
      v("record_port", record_port,
        "record: UDP port to receive on (0 = any free port, reported as counter 'port')",
        config::Range{0, 65535});
      v("record_count", record_count, "record: stop after this many datagrams (0 = until stopped)",
        config::Range{0, 2e9});
      v("record_duration_s", record_duration_s, "record: stop after this long (0 = until stopped)",
        config::Range{0, 1e7});
      v("receive_buffer_bytes", receive_buffer_bytes, "record: UDP receive buffer (SO_RCVBUF)",
        config::Range{4096, 1 << 30});
    }
  };

  void configure(const Config& cfg, Context& ctx);
  void activate(Context& ctx);
  StepResult step(Context& ctx);
  void deactivate(Context& ctx);

 private:
  enum class Mode { bvh, capture, record };
  StepResult step_bvh(Context& ctx);
  StepResult step_capture(Context& ctx);
  StepResult step_record(Context& ctx);
  void send_frame(uint64_t i);
  void sleep_until(int64_t due_mono_ns) const;
  void counters(Context& ctx);

  Config cfg_;
  Mode mode_ = Mode::bvh;
  bool send_mvn_ = false;
  bool send_skeleton_ = false;
  double position_scale_ = 1.0;  // metres -> stream units
  int64_t t0_mono_ns_ = 0;
  // BVH
  double frame_time_s_ = 0;
  std::vector<std::array<motion::SegmentPose, 23>> frames_;
  uint64_t next_ = 0;  // index of the next frame to play (counts on across loops)
  std::vector<mvn_gateway::SegmentQuat> items_;
  std::vector<std::vector<uint8_t>> datagrams_;
  msg::Skeleton skeleton_;
  std::unique_ptr<dds::Writer<msg::Skeleton>> skeleton_writer_;
  // capture replay
  std::optional<CaptureReader> reader_;
  CaptureRecord record_;
  bool have_record_ = false;
  uint64_t loop_offset_ns_ = 0;
  uint64_t first_record_t_ns_ = 0;
  uint64_t last_record_t_ns_ = 0;
  bool have_first_ = false;
  // record
  std::optional<CaptureWriter> writer_;
  std::unique_ptr<mvn_gateway::ReceiveBatch> batch_;
  int64_t record_until_mono_ns_ = 0;
  // UDP
  std::optional<mvn_gateway::UdpSocket> socket_;
  sockaddr_in destination_{};
  // counters
  uint64_t frames_sent_ = 0;
  uint64_t datagrams_sent_ = 0;
  uint64_t send_errors_ = 0;
  uint64_t skeletons_ = 0;
  uint64_t loops_ = 0;
  uint64_t recorded_ = 0;
  int64_t max_lateness_ns_ = 0;
};

}  // namespace mimic::replay
