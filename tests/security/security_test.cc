// DDS Security with Cyclone 0.10's plugins (authentication, access control, encryption) on real
// hvss-server / hvss-client / hvss-observe processes. The PKI comes from
// deploy/security/make_test_pki.sh, run at test time into a temporary folder: identities server,
// alice and observer may use session A; mallory only session B. A second, unrelated run of the
// script makes a rogue PKI whose "alice" (here: eve) is self-consistent but unknown to session A's
// CAs. Every process gets --security with its own folder.
//
// DDS safety: CYCLONEDDS_URI is removed from the children's environment, so they use the
// programs' embedded loopback-only configuration, with the security fragment appended.

#include "tests/support/child_process.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::exits_with;
using hvss::testing::read_json;
using hvss::testing::read_text;

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

class Security : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    pki_ = fs::temp_directory_path() / ("hvss_pki_" + std::to_string(getpid()));
    fs::remove_all(pki_);
    session_a_ = "sec-a-" + std::to_string(getpid());
    const std::string script = std::string(HVSS_SOURCE_DIR) + "/deploy/security/make_test_pki.sh";
    const std::string quiet =
        " > " + (fs::temp_directory_path() / "hvss_pki.log").string() + " 2>&1";
    made_ =
        std::system((script + " " + pki_.string() + " --session " + session_a_ +
                     " --other-session sec-b" + quiet)
                        .c_str()) == 0 &&
        std::system((script + " " + (pki_ / "rogue").string() + " --session " + session_a_ + quiet)
                        .c_str()) == 0;
  }
  static void TearDownTestSuite() { fs::remove_all(pki_); }

  void SetUp() override {
    ASSERT_TRUE(made_) << "deploy/security/make_test_pki.sh failed (is openssl installed?)";
    dir_ =
        fs::temp_directory_path() / ("hvss_sec_" + std::to_string(getpid()) + "_" +
                                     testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = std::to_string(1 + getpid() % 200);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::vector<std::string> server_args(const fs::path& identity, const std::string& duration) {
    return {"--scene",         kScene,           "--domain",
            domain_,           "--session",      session_a_,
            "--duration",      duration,         "--security",
            identity.string(), "--summary-json", (dir_ / "server.json").string()};
  }
  // A seat-0 client pressing the tumour; identity empty: no security at all.
  std::vector<std::string> client_args(const std::string& name, const fs::path& identity,
                                       const std::string& duration) {
    std::vector<std::string> a{"--device",
                               "sim",
                               "--server",
                               "--scene",
                               kScene,
                               "--domain",
                               domain_,
                               "--session",
                               session_a_,
                               "--duration",
                               duration,
                               "--wait-server",
                               "10",
                               "--summary-json",
                               (dir_ / (name + ".json")).string()};
    if (!identity.empty()) a.insert(a.end(), {"--security", identity.string()});
    return a;
  }
  Child start(const std::string& program, const std::vector<std::string>& args,
              const std::string& log) {
    return Child(program, args, dir_ / log, env_);
  }

  static inline fs::path pki_;
  static inline std::string session_a_;
  static inline bool made_ = false;
  const std::vector<std::string> env_{"CYCLONEDDS_URI"};
  fs::path dir_;
  std::string domain_;
};

TEST_F(Security, PermittedParticipantsExchangeCommandsFeedbackAndMeshes) {
  Child server = start("hvss-server", server_args(pki_ / "server", "8"), "server.log");
  Child client = start("hvss-client", client_args("alice", pki_ / "alice", "5"), "alice.log");
  Child observer = start("hvss-observe",
                         {"--domain", domain_, "--session", session_a_, "--security",
                          (pki_ / "observer").string(), "--until-server-stops", "--duration", "40",
                          "--summary-json", (dir_ / "observer.json").string()},
                         "observer.log");
  ASSERT_TRUE(exits_with(client, 0, 60s));
  ASSERT_TRUE(exits_with(server, 0, 60s));
  ASSERT_TRUE(exits_with(observer, 0, 30s));

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "alice.json");
  const auto o = read_json(dir_ / "observer.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  ASSERT_TRUE(c.is_object()) << client.log();
  ASSERT_TRUE(o.is_object()) << observer.log();
  EXPECT_GT(s["commands_received"].get<double>(), 100) << s.dump();
  EXPECT_GT(c["server"]["feedback_received"].get<double>(), 100) << c.dump();
  EXPECT_GT(c["peak_device_force_n"].get<double>(), 0.05) << c.dump();
  EXPECT_TRUE(o["saw_server"].get<bool>()) << observer.log();
  EXPECT_TRUE(o["mesh"]["at_final_step"].get<bool>()) << observer.log();
  EXPECT_GT(o["mesh"]["deltas_applied"].get<double>(), 10) << o.dump();
}

// mallory holds a valid certificate of the session's CA but permissions for another session: her
// own participant refuses to create the session-A endpoints (local access control). A client
// with no security at all, and eve with a certificate and permissions from another CA, are
// refused by the server's side (authentication / remote access control): the server receives no
// command from any of them and none of them receives feedback.
TEST_F(Security, ParticipantsWithoutPermissionCanNeitherPublishNorRead) {
  Child server = start("hvss-server", server_args(pki_ / "server", "9"), "server.log");
  Child mallory =
      start("hvss-client", client_args("mallory", pki_ / "mallory", "4"), "mallory.log");
  Child plain = start("hvss-client", client_args("plain", {}, "4"), "plain.log");
  Child eve = start("hvss-client", client_args("eve", pki_ / "rogue" / "alice", "4"), "eve.log");
  Child peeker = start("hvss-observe",
                       {"--domain", domain_, "--session", session_a_, "--duration", "6",
                        "--summary-json", (dir_ / "peeker.json").string()},
                       "peeker.log");

  ASSERT_TRUE(exits_with(mallory, 1, 60s));
  EXPECT_NE(mallory.log().find("Not Allowed By Security"), std::string::npos) << mallory.log();

  for (auto* child : {&plain, &eve}) {
    ASSERT_TRUE(exits_with(*child, 0, 60s));
  }
  ASSERT_TRUE(exits_with(peeker, 0, 60s));
  ASSERT_TRUE(exits_with(server, 0, 60s));

  const auto s = read_json(dir_ / "server.json");
  ASSERT_TRUE(s.is_object()) << server.log();
  EXPECT_EQ(s["commands_received"].get<int>(), 0) << s.dump();
  // It ran and published the session (status, keyframes, deltas) that nobody here could read.
  EXPECT_GT(s["steps"].get<double>(), 100) << s.dump();
  EXPECT_GT(s["mesh_keyframes_sent"].get<double>(), 0) << s.dump();
  for (const char* name : {"plain", "eve"}) {
    const auto c = read_json(dir_ / (std::string(name) + ".json"));
    ASSERT_TRUE(c.is_object()) << name;
    EXPECT_EQ(c["server"]["feedback_received"].get<int>(), 0) << name << ": " << c.dump();
    EXPECT_EQ(c["accepted_feedback"].get<int>(), 0) << name << ": " << c.dump();
  }
  // An unauthenticated observer sees neither the session status nor any mesh.
  const auto p = read_json(dir_ / "peeker.json");
  ASSERT_TRUE(p.is_object()) << peeker.log();
  EXPECT_FALSE(p["saw_server"].get<bool>()) << p.dump();
  EXPECT_EQ(p["mesh"]["keyframes_applied"].get<int>(), 0) << p.dump();
}

// A signed document edited after signing no longer verifies against the permissions CA: the
// participant is not created, the process says so and exits non-zero before touching the session.
TEST_F(Security, TamperedPermissionsOrGovernanceAreRefused) {
  for (const std::string doc : {"permissions.p7s", "governance.p7s"}) {
    const fs::path forged = dir_ / ("forged_" + doc);
    fs::create_directories(forged);
    for (const auto& f : fs::directory_iterator(pki_ / "alice")) {
      fs::copy_file(f.path(), forged / f.path().filename());
    }
    // Widen what the signed text allows (a partition or a protection kind), keep the signature.
    std::string text = read_text(forged / doc);
    // (Both edits leave valid documents: only the signature can tell.)
    const std::string from =
        doc == "permissions.p7s" ? session_a_ : "<discovery_protection_kind>ENCRYPT";
    const std::string to = doc == "permissions.p7s" ? std::string(session_a_.size(), '*')
                                                    : "<discovery_protection_kind>NONE";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << doc;
    text.replace(at, from.size(), to);
    std::ofstream(forged / doc, std::ios::trunc) << text;

    Child client =
        start("hvss-client", client_args("forged", forged, "3"), "forged_" + doc + ".log");
    ASSERT_TRUE(exits_with(client, 1, 60s));
    EXPECT_NE(client.log().find("dds_create_participant"), std::string::npos) << doc << "\n"
                                                                              << client.log();
    EXPECT_NE(client.log().find("refused by DDS Security"), std::string::npos) << doc << "\n"
                                                                               << client.log();
    EXPECT_NE(client.log().find("signature failure"), std::string::npos)  // Cyclone's reason
        << doc << "\n"
        << client.log();
  }
}

TEST_F(Security, MissingSecurityFileIsNamed) {
  const fs::path partial = dir_ / "partial";
  fs::create_directories(partial);
  fs::copy_file(pki_ / "alice" / "cert.pem", partial / "cert.pem");
  Child client = start("hvss-client", client_args("partial", partial, "3"), "partial.log");
  ASSERT_TRUE(exits_with(client, 1, 30s));
  EXPECT_NE(client.log().find("identity_ca.pem is missing"), std::string::npos) << client.log();
}

}  // namespace
