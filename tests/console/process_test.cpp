// The console as a real process (docs/console.md): the page and its access rules over real
// sockets, TLS, bad configuration; Foxglove's own ws-protocol client; abuse from many clients.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>

#include "console_support.hpp"
#include "domain.hpp"
#include "eventually.hpp"
#include "health_probe.hpp"
#include "mimic/record/mcap.hpp"
#include "mimic/robot_model/profile.hpp"
#include "operator.hpp"
#include "temp_dir.hpp"

namespace mimic {
namespace {

using std::chrono::milliseconds;
using test::ConsoleUnderTest;

TEST(ConsoleServer, ServesThePageOnLoopbackAndNothingElse) {
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for())) << c.process->output();
  EXPECT_TRUE(c.token.empty()) << "loopback needs no token by default";
  auto r = test::http_request(c.port, "GET", "/");
  ASSERT_EQ(r.status, 200) << r.headers;
  EXPECT_NE(r.body.find("<html"), std::string::npos);
  EXPECT_NE(r.body.find("console.js"), std::string::npos);
  EXPECT_NE(r.headers.find("Content-Security-Policy"), std::string::npos);
  r = test::http_request(c.port, "GET", "/console.js");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers.find("text/javascript"), std::string::npos);
  EXPECT_EQ(test::http_request(c.port, "GET", "/../../../../etc/passwd").status, 404);
  EXPECT_EQ(test::http_request(c.port, "GET", "/%2e%2e/%2e%2e/etc/passwd").status, 404);
  EXPECT_EQ(test::http_request(c.port, "POST", "/").status, 405);
  EXPECT_EQ(test::http_request(c.port, "HEAD", "/").status, 200);
  // a WebSocket upgrade without a known subprotocol is refused before the upgrade
  r = test::http_request(
      c.port, "GET", "/ws",
      {"Upgrade: websocket", "Connection: Upgrade", "Sec-WebSocket-Version: 13",
       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==", "Sec-WebSocket-Protocol: nonsense"});
  EXPECT_EQ(r.status, 400);
  // DNS rebinding: a site whose name resolves to 127.0.0.1 sends its own name as Host - refused
  // (no token on loopback: the Host must be a loopback name)
  EXPECT_EQ(test::http_request(c.port, "GET", "/", {"Host: evil.example:" + std::to_string(c.port)})
                .status,
            403);
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/", {"Host: localhost:" + std::to_string(c.port)}).status,
      200);
  // Foxglove clients: no Origin (desktop, tools) or a listed web app; other sites are refused
  auto foxglove_upgrade = [&](const std::string& origin) {
    std::vector<std::string> h{"Upgrade: websocket", "Connection: Upgrade",
                               "Sec-WebSocket-Version: 13",
                               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
                               "Sec-WebSocket-Protocol: foxglove.websocket.v1"};
    if (!origin.empty()) h.push_back("Origin: " + origin);
    return test::http_request(c.port, "GET", "/", h).status;
  };
  EXPECT_EQ(foxglove_upgrade("https://evil.example"), 401);
  EXPECT_EQ(foxglove_upgrade("https://app.foxglove.dev"), 101);
  EXPECT_EQ(foxglove_upgrade(""), 101);
  // it listens on loopback only: not on the machine's other addresses
  EXPECT_NE(c.process->output().find("http://127.0.0.1:"), std::string::npos);
}

TEST(ConsoleServer, BeyondLoopbackATokenIsGeneratedPrintedAndRequired) {
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for(), {"--set", "bind=0.0.0.0"})) << c.process->output();
  ASSERT_EQ(c.token.size(), 32u) << c.process->output();
  EXPECT_EQ(test::http_request(c.port, "GET", "/").status, 401);
  EXPECT_EQ(test::http_request(c.port, "GET", "/?token=wrong").status, 401);
  EXPECT_EQ(test::http_request(c.port, "GET", "/?token=" + c.token + "x").status, 401);
  const auto page = test::http_request(c.port, "GET", "/?token=" + c.token);
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/console.js", {"Authorization: Bearer " + c.token}).status,
      200);
  // the page's own scripts come with the cookie index.html set (HttpOnly, SameSite=Strict, its
  // name per port: cookies are not isolated by port)
  const std::string cookie = "mimic_console_token_" + std::to_string(c.port);
  EXPECT_NE(page.headers.find("Set-Cookie: " + cookie + "=" + c.token), std::string::npos)
      << page.headers;
  EXPECT_NE(page.headers.find("HttpOnly; SameSite=Strict"), std::string::npos) << page.headers;
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/console.js", {"Cookie: a=b; " + cookie + "=" + c.token})
          .status,
      200);
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/console.js", {"Cookie: " + cookie + "=nope"}).status,
      401);
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/console.js", {"Cookie: mimic_console_token_1=" + c.token})
          .status,
      401);  // another port's cookie
  // with a token, the Host may be the machine's name or address (DNS rebinding needs the token)
  EXPECT_EQ(
      test::http_request(c.port, "GET", "/?token=" + c.token, {"Host: robot-laptop:1"}).status,
      200);
  // and from a file
  test::TempDir dir;
  const std::string file = dir.path() + "/token";
  std::ofstream(file) << "0123456789abcdef-file-token\n";
  ConsoleUnderTest f;
  ASSERT_TRUE(f.start(test::domain_for(), {"--set", "bind=0.0.0.0", "--set", "token_file=" + file}))
      << f.process->output();
  EXPECT_EQ(f.token, "0123456789abcdef-file-token");
  EXPECT_EQ(test::http_request(f.port, "GET", "/?token=0123456789abcdef-file-token").status, 200);
  EXPECT_EQ(test::http_request(f.port, "GET", "/").status, 401);
}

TEST(ConsoleServer, BadConfigurationIsRefusedWithExit2AndABusyPortWithExit3) {
  auto exit_of = [](std::vector<std::string> extra) {
    test::Process p(test::named_node_args(CONSOLE_EXE, "console", test::domain_for(), extra), {},
                    true);
    auto code = p.wait(milliseconds(30000));
    p.drain();
    return std::make_pair(code.value_or(-1), p.output());
  };
  for (const auto& bad : std::vector<std::vector<std::string>>{
           {"--set", "no_such_key=1"},
           {"--set", "token=short"},
           {"--set", "token=has spaces in it, 1234"},
           {"--set", "plot_joints=[NotAJoint]"},
           {"--set", "port=70000"},
           {"--set", "token=0123456789abcdef", "--set", "token_file=/etc/hostname"},
           {"--set", "token_file=/nonexistent/token"},
           {"--set", "robot=no_such_robot"}}) {
    auto [code, out] = exit_of(bad);
    EXPECT_EQ(code, 2) << bad[1] << "\n" << out;
  }
  ConsoleUnderTest first;
  ASSERT_TRUE(first.start(test::domain_for())) << first.process->output();
  auto [code, out] = exit_of({"--set", "port=" + std::to_string(first.port)});
  EXPECT_EQ(code, 3) << out;
  EXPECT_NE(out.find("cannot serve"), std::string::npos) << out;
  std::tie(code, out) = exit_of({"--set", "tls_cert=/nonexistent.pem", "--set", "tls_key=/x.pem"});
  EXPECT_EQ(code, 3) << out;
}

TEST(ConsoleServer, TlsServesHttpsAndWssOnly) {
  ASSERT_TRUE(std::filesystem::exists(OPENSSL_EXE)) << "openssl (scripts/deps.sh)";
  ASSERT_EQ(test::console_npm(), "");
  test::TempDir dir;
  int code = 0;
  test::run_capture(std::string(OPENSSL_EXE) +
                        " req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 " +
                        "-nodes -days 1 -subj /CN=127.0.0.1 -keyout " + dir.path() +
                        "/key.pem -out " + dir.path() + "/cert.pem 2>&1",
                    code);
  ASSERT_EQ(code, 0);
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for(), {"--set", "tls_cert=" + dir.path() + "/cert.pem", "--set",
                                           "tls_key=" + dir.path() + "/key.pem"}))
      << c.process->output();
  EXPECT_EQ(c.scheme, "https");
  auto s = test::node_script("tls_check.mjs", {"--port", std::to_string(c.port)});
  auto rc = s->wait(milliseconds(60000));
  s->drain();
  EXPECT_EQ(rc.value_or(-1), 0) << s->output();
  EXPECT_TRUE(test::final_line(s->output()).value("ok", false)) << s->output();
}

TEST(ConsoleFoxglove, FoxglovesClientListsChannelsAndDecodesJointStateWithTheAdvertisedSchema) {
  ASSERT_EQ(test::console_npm(), "");
  test::Process adapter(
      test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                            {"--set", "backend=kinematic", "--set", "speech.output=off"}),
      {}, true);
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for())) << c.process->output();
  auto s = test::node_script(
      "foxglove_client.mjs",
      {"--url", c.ws_url(), "--topic", "robot/joint_state", "--count", "5", "--timeout-s", "60"});
  auto rc = s->wait(milliseconds(90000));
  s->drain();
  ASSERT_EQ(rc.value_or(-1), 0) << s->output() << c.process->output();
  auto profile = robot_model::RobotProfile::load_by_id("nao_v5");
  ASSERT_TRUE(profile);
  int decoded = 0;
  bool channel_listed = false;
  for (const auto& j : test::json_lines(s->output())) {
    if (j.value("event", "") == "channels") {
      for (const auto& ch : j["channels"]) {
        if (ch["topic"] == "robot/joint_state") {
          channel_listed = true;
          EXPECT_EQ(ch["schemaName"], "mimic::msg::JointState");
          EXPECT_EQ(ch["schemaEncoding"], "omgidl");
          EXPECT_EQ(ch["encoding"], "cdr");
        }
      }
    }
    // a decoded message: the robot's own joint names, finite positions, its profile id
    if (j.value("event", "") != "message" || !j.contains("value")) continue;
    const nlohmann::json* m = &j["value"];
    ++decoded;
    EXPECT_EQ((*m)["robot"], "nao_v5");
    ASSERT_EQ((*m)["names"].size(), profile->joint_names().size());
    for (size_t i = 0; i < profile->joint_names().size(); ++i)
      EXPECT_EQ((*m)["names"][i], profile->joint_names()[i]);
    for (const auto& p : (*m)["positions"]) EXPECT_TRUE(p.is_number()) << p;
  }
  EXPECT_TRUE(channel_listed) << s->output();
  EXPECT_EQ(decoded, 5) << s->output();
}

TEST(ConsoleAbuse, BadFramesWrongTokensAndFiftyVanishingClientsLeaveItServingInBoundedMemory) {
  ASSERT_EQ(test::console_npm(), "");
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  test::Process adapter(
      test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                            {"--set", "backend=kinematic", "--set", "speech.output=off"}),
      {}, true);
  const std::string token = "abuse-test-token-0123456789";
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for(), {"--set", "token=" + token})) << c.process->output();
  ASSERT_EQ(c.token, token);
  const long rss_before = test::rss_kb(c.process->pid());
  auto s = test::node_script(
      "bad_clients.mjs",
      {"--host", "127.0.0.1", "--port", std::to_string(c.port), "--token", token, "--clients", "50",
       "--pid", std::to_string(c.process->pid()), "--timeout-s", "120"});
  auto rc = s->wait(milliseconds(170000));
  s->drain();
  EXPECT_EQ(rc.value_or(-1), 0) << s->output();
  for (const auto& j : test::json_lines(s->output())) {
    if (j.value("event", "") == "case") {
      EXPECT_TRUE(j.value("ok", false)) << j.dump();
    }
  }
  const long rss_after = test::rss_kb(c.process->pid());
  ASSERT_GT(rss_after, 0) << "the console died\n" << c.process->output();
  std::printf("console RSS: %ld kB before, %ld kB after the abuse\n", rss_before, rss_after);
  ::testing::Test::RecordProperty("console_rss_before_kb", std::to_string(rss_before));
  ::testing::Test::RecordProperty("console_rss_after_kb", std::to_string(rss_after));
#if defined(__SANITIZE_ADDRESS__)
  // ASan keeps freed memory in its quarantine (256 MB by default): resident, not leaked
  const long bound_kb = (64 + 256) * 1024;
#else
  const long bound_kb = 64 * 1024;
#endif
  EXPECT_LT(rss_after - rss_before, bound_kb)
      << "memory grew by more than " << bound_kb / 1024 << " MB";
  // still serving, and it counted what it refused
  EXPECT_EQ(test::http_request(c.port, "GET", "/?token=" + token).status, 200);
  auto h = probe.wait_health(
      "console",
      [](const msg::Health& x) {
        return test::counter_or(x, "refused_auth", 0) > 0 &&
               test::counter_or(x, "bad_frames", 0) > 0 &&
               test::counter_or(x, "clients_accepted", 0) >= 150;
      },
      milliseconds(10000));
  EXPECT_TRUE(h) << "refused_auth / bad_frames / clients_accepted not counted";
}

// The console's engage reaches processes that start later (transient local) until the e-stop is
// reset; after the reset a restarted robot adapter is not latched again by that old engage.
TEST(ConsoleEStop, AResetWithdrawsTheConsolesEngageFromWhatLaterProcessesReceive) {
  ASSERT_EQ(test::console_npm(), "");
  test::TempDir state;
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  const std::vector<std::string> env{"MIMIC_STATE_DIR=" + state.path()};
  auto adapter_args =
      test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                            {"--set", "backend=kinematic", "--set", "speech.output=off"});
  auto adapter = std::make_unique<test::Process>(adapter_args, env, true);
  test::Process safety(test::named_node_args(SAFETY_FILTER_EXE, "safety", test::domain_for(), {}),
                       env, true);
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for())) << c.process->output();
  for (const char* who : {"adapter", "safety"})
    ASSERT_TRUE(probe.wait_active(who, milliseconds(30000))) << who;
  auto latched = [&](uint64_t v) {
    return probe.wait_health(
        "adapter",
        [&](const msg::Health& h) {
          return h.state() == msg::LIFECYCLE_ACTIVE && test::counter_or(h, "estop_latched", 9) == v;
        },
        milliseconds(30000));
  };
  // engage from the page: latched; a restarted adapter gets the engage (it is still engaged)
  auto run = [&](const nlohmann::json& steps) {
    auto s = test::node_script("session.mjs",
                               {"--url", c.ws_url(), "--steps", steps.dump(), "--timeout-s", "60"});
    auto rc = s->wait(milliseconds(90000));
    s->drain();
    return std::make_pair(rc.value_or(-1), s->output());
  };
  auto [rc, out] = run(nlohmann::json::array(
      {{{"send", {{"op", "estop"}}}}, {{"wait", "s.safety && s.safety.estop_latched"}}}));
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(latched(1));
  // reset from the page (confirmed, fresh view): unlatched
  std::tie(rc, out) = run(nlohmann::json::array(
      {{{"wait", "s.safety && s.safety.estop_latched"}},
       {{"send", {{"op", "reset"}, {"confirm", true}, {"view_seq", "newest"}}}},
       {{"wait", "s.safety && !s.safety.estop_latched"}}}));
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(latched(0));
  // the console withdrew its engage once the reset was through: a restarted adapter stays unlatched
  ASSERT_TRUE(c.process->wait_for_line("engage is withdrawn", milliseconds(10000)))
      << c.process->output();
  adapter->signal(SIGKILL);
  adapter->wait(milliseconds(10000));
  adapter = std::make_unique<test::Process>(adapter_args, env, true);
  auto h = probe.wait_health(
      "adapter",
      [](const msg::Health& x) {
        return x.state() == msg::LIFECYCLE_ACTIVE && test::counter_or(x, "estop_latched", 9) != 9 &&
               x.uptime_ns() > 1'500'000'000LL;  // past its startup hold: history delivered
      },
      milliseconds(30000));
  ASSERT_TRUE(h) << adapter->output();
  EXPECT_EQ(test::counter_or(*h, "estop_latched", 9), 0u)
      << "the restarted adapter was latched by the console's old engage\n"
      << adapter->output();
}

// A page starts and stops a recording (mimic_record) and runs a calibration session (mimic
// calibrate, with the simulated operator imitating the robot): what the page shows comes from
// the tools' own output, what they wrote is checked on disk.
TEST(ConsoleTools, APageRecordsAndRunsACalibrationSession) {
  ASSERT_EQ(test::console_npm(), "");
  test::TempDir dir;
  test::HealthProbe probe(test::domain_for(), test::topic_namespace());
  ASSERT_TRUE(probe.ok());
  test::Process adapter(test::named_node_args(ROBOT_ADAPTER_EXE, "adapter", test::domain_for(),
                                              {"--set", "backend=kinematic", "--set",
                                               "speech_dir=" + dir.path() + "/speech"}),
                        {}, true);
  test::Process safety(test::named_node_args(SAFETY_FILTER_EXE, "safety", test::domain_for(), {}),
                       {}, true);
  for (const char* who : {"adapter", "safety"})
    ASSERT_TRUE(probe.wait_active(who, milliseconds(30000))) << who;
  auto e = test::estop_tool(SAFETY_ESTOP_EXE, test::domain_for(), "enable");
  ASSERT_TRUE(e.ok()) << e.output;
  test::Process op(test::named_node_args(SIM_OPERATOR_EXE, "operator", test::domain_for(),
                                         {"--set", "lag_s=0.1", "--set", "noise_deg=1"}),
                   {}, true);
  const std::string config = dir.path() + "/console.yaml";
  std::ofstream(config)
      << "record_dir: " << dir.path() << "/rec\n"
      << "calibration_dir: " << dir.path() << "/cal\n"
      << "calibrate_args: [--set, 'motions=[arms_forward]', --set, repetitions=2, "
         "--set, speed=3, --set, sample_rate_hz=20, --set, announce_s=0.3, --set, "
         "countdown_s=0.1, --set, move_s=0.5, --set, 'trainers=[lm]', --set, "
         "heldout_fraction=0.5]\n";
  ConsoleUnderTest c;
  ASSERT_TRUE(c.start(test::domain_for(), {"--config", config})) << c.process->output();
  const nlohmann::json steps = nlohmann::json::array({
      // the text box: robot/speech, which the robot adapter speaks (its counter, on the page)
      {{"send", {{"op", "say"}, {"text", "Hello from the console page"}, {"language", "en"}}}},
      {{"wait", "s.speech && s.speech.text === 'Hello from the console page'"}},
      {{"wait",
        "s.components.some((c) => c.instance === 'adapter' && "
        "c.counters.speech_requests >= 1)"},
       {"label", "the adapter got the speech"}},
      {{"send", {{"op", "say"}, {"text", std::string(600, 'a')}}}, {"expect", false}},
      {{"send", {{"op", "record"}, {"start", true}}}},
      {{"wait", "s.recording.active && s.recording.seconds > 1.5 && s.recording.bytes > 20000"},
       {"label", "recording"}},
      {{"send", {{"op", "record"}, {"start", true}}}, {"expect", false}},  // one at a time
      {{"send", {{"op", "record"}, {"start", false}}}},
      {{"wait", "!s.recording.active && s.recording.error === ''"}, {"label", "recorded"}},
      {{"send", {{"op", "record"}, {"start", false}}}, {"expect", false}},  // nothing to stop
      {{"send", {{"op", "calibrate"}, {"start", true}}}},
      {{"wait",
        "s.calibration.active && s.calibration.motions === 1 && "
        "s.calibration.prompt.length > 0"},
       {"label", "prompt"}},
      {{"wait", "s.speech && s.speech.text.length > 0"}, {"label", "the robot speaks"}},
      {{"wait", "s.calibration.done && !s.calibration.active && s.calibration.results.length > 0"},
       {"label", "done"}},
  });
  auto s = test::node_script("session.mjs",
                             {"--url", c.ws_url(), "--steps", steps.dump(), "--timeout-s", "300"});
  auto rc = s->wait(milliseconds(320000));
  s->drain();
  ASSERT_EQ(rc.value_or(-1), 0) << s->output() << c.process->output();
  // the recording is a complete MCAP file with the pipeline's topics
  std::string file;
  for (const auto& j : test::json_lines(s->output()))
    if (j.value("label", "") == "recorded") file = j["state"]["recording"]["file"];
  ASSERT_FALSE(file.empty()) << s->output();
  record::McapReader mcap(file);
  EXPECT_TRUE(mcap.truncated().empty()) << mcap.truncated();
  bool joint_state = false;
  for (const auto& [id, ch] : mcap.channels())
    joint_state = joint_state || ch.topic.find("robot/joint_state") != std::string::npos;
  EXPECT_TRUE(joint_state) << "robot/joint_state not recorded";
  EXPECT_GT(mcap.messages().size(), 10u);
  // the session wrote its model and report; the page had the per-joint results
  nlohmann::json done;
  for (const auto& j : test::json_lines(s->output()))
    if (j.value("label", "") == "done") done = j["state"]["calibration"];
  const std::string out = done.value("directory", "");
  for (const char* f : {"model.pb", "report.json", "retarget_learned.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << out << "/" << f;
  // its per-joint plots are served to the page (PNG)
  ASSERT_FALSE(done["plots"].empty()) << done.dump();
  for (const auto& url : done["plots"]) {
    const auto r = test::http_request(c.port, "GET", url.get<std::string>());
    EXPECT_EQ(r.status, 200) << url;
    EXPECT_EQ(r.body.substr(1, 3), "PNG") << url;
  }
  std::printf("calibration from the page: %zu joint results, summary %s\n", done["results"].size(),
              done["summary"].dump().c_str());
  EXPECT_GE(done["results"].size(), 4u);
  for (const auto& r : done["results"]) {
    EXPECT_EQ(r["trainer"], "lm");
    EXPECT_GE(r["train_error_pct"].get<double>(), 0);
  }
}

}  // namespace
}  // namespace mimic
