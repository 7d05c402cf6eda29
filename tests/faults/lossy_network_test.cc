// Lossy, delayed and reordered traffic (docs/RELIABILITY.md, Faults). Lossy: the server's DDS drops
// a fraction of every packet it sends -- Cyclone's own loss injection, Internal/Test/XmitLossiness,
// in a config made from deploy/cyclonedds/loopback.xml (loopback only) -- while the client presses
// the tumour and rebuilds the server's meshes from keyframes and deltas. Best-effort Feedback is
// simply lost; the reliable mesh deltas and keyframes are repaired by DDS's retransmissions.
// Nothing may crash or go NaN, the device force stays within its limit, and the client's meshes end
// at the server's final mesh within the codec's bound.
#include "tests/faults/fault_fixture.h"
#include "tests/support/mesh_compare.h"

#include "common/trace/trace_reader.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace {

using namespace std::chrono_literals;
using hvss::testing::Child;
using hvss::testing::FaultTest;
using hvss::testing::read_json;

// One way of damaging the server's traffic: Cyclone's own loss injection (per mille of every
// packet the server sends), or the #5 delay line on everything the server writes (common/netsim,
// hvss-server --net-*: delay, jitter that reorders, loss).
struct Impairment {
  const char* name;
  int xmit_per_mille;                     // Cyclone Internal/Test/XmitLossiness; 0: off
  std::vector<std::string> server_flags;  // --net-* flags of hvss-server
  double loss;                            // the share of messages it loses
};

class LossyNetwork : public FaultTest, public testing::WithParamInterface<Impairment> {};

INSTANTIATE_TEST_SUITE_P(
    Faults, LossyNetwork,
    testing::Values(Impairment{"XmitLossiness10", 100, {}, 0.1},
                    Impairment{"XmitLossiness30", 300, {}, 0.3},
                    Impairment{"DelayedReorderedLossy",
                               0,
                               {"--net-delay", "20", "--net-jitter", "10", "--net-reorder",
                                "--net-loss", "0.1", "--net-direction", "out"},
                               0.1}),
    [](const testing::TestParamInfo<Impairment>& i) { return std::string(i.param.name); });

TEST_P(LossyNetwork, NoNanAndTheMeshConvergesToTheServers) {
  const Impairment& impairment = GetParam();
  auto sargs = server_args("5");
  for (const auto& a :
       {std::string("--mesh-rate"), std::string("60"), std::string("--keyframe-interval"),
        std::string("1"), std::string("--summary-json"), (dir_ / "server.json").string(),
        std::string("--final-mesh"), (dir_ / "server_mesh.json").string()})
    sargs.push_back(a);
  sargs.insert(sargs.end(), impairment.server_flags.begin(), impairment.server_flags.end());
  auto cargs = client_args("8");
  for (const auto& a :
       {std::string("--wait-server"), std::string("60"), std::string("--mesh-wait"),
        std::string("20"), std::string("--mesh-out"), (dir_ / "client_mesh.json").string(),
        std::string("--trace"), (dir_ / "client.trace").string(), std::string("--summary-json"),
        (dir_ / "client.json").string()})
    cargs.push_back(a);
  // Only the server is impaired: with XmitLossiness every packet it sends (data, heartbeats,
  // discovery) may be lost; the delay line acts on the messages it writes.
  std::vector<std::string> env;
  if (impairment.xmit_per_mille > 0)
    env.push_back("CYCLONEDDS_URI=" + lossy_config(impairment.xmit_per_mille));
  Child server("hvss-server", sargs, dir_ / "server.log", env);
  Child client("hvss-client", cargs, dir_ / "client.log");
  ASSERT_TRUE(server.started() && client.started());
  const auto server_code = server.wait(120s);
  ASSERT_TRUE(server_code.has_value()) << server.log();
  EXPECT_EQ(*server_code, 0) << server.log();
  const auto client_code = client.wait(60s);
  ASSERT_TRUE(client_code.has_value()) << client.log();
  EXPECT_EQ(*client_code, 0) << client.log();

  const auto s = read_json(dir_ / "server.json");
  const auto c = read_json(dir_ / "client.json");
  const auto sm = read_json(dir_ / "server_mesh.json");
  const auto cm = read_json(dir_ / "client_mesh.json");
  ASSERT_TRUE(s.is_object() && sm.is_object()) << server.log();
  ASSERT_TRUE(c.is_object() && cm.is_object()) << client.log();
  EXPECT_EQ(s["non_finite_steps"].get<int>(), 0);
  EXPECT_GT(s["contact_steps"].get<double>(), 20) << s.dump();  // the tissue was deformed
  EXPECT_GT(s["mesh_deltas_sent"].get<double>(), 10) << s.dump();

  // The loss was real: a clear share of the best-effort feedback never arrived (Cyclone packs one
  // sample per packet at this rate). Without it this test would prove nothing.
  const double sent = s["feedback_sent"].get<double>();
  const double received = c["server"]["feedback_received"].get<double>();
  EXPECT_GT(sent, 100);
  EXPECT_LT(received, sent * (1.0 - 0.3 * impairment.loss)) << "no loss was injected?";
  EXPECT_GT(received, 0);
  // Lost is not damaged: nothing that arrived failed a check.
  EXPECT_EQ(c["server"]["feedback_dropped"].get<int>(), 0) << c.dump();
  EXPECT_EQ(c["rejected_feedback"].get<int>(), 0) << c.dump();
  const auto& m = c["mesh"];
  ASSERT_TRUE(m.is_object()) << c.dump();
  EXPECT_EQ(m["deltas_rejected"]["malformed"].get<int>(), 0) << m.dump();
  // Deltas kept flowing through the loss (DDS repaired most); the ones it could not repair within
  // the 16-deep history left an object out of sync until the next keyframe -- the periodic ones
  // while running, the final one at the end (networked_server.h).
  EXPECT_GT(m["deltas_applied"].get<double>(), 10) << m.dump();
  std::printf("%s: %.0f of %.0f feedback received; mesh: %s\n", impairment.name, received, sent,
              m.dump().c_str());

  hvss::testing::expect_meshes_match(sm, cm);

  // The device never saw a NaN or more than its peak force.
  const auto t = hvss::trace::read_trace(dir_ / "client.trace");
  ASSERT_FALSE(t.damage());
  ASSERT_GT(t.rows(), 1000u);
  const std::size_t dev = t.column("device_x_n").value();
  double peak = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const auto r = t.row(i);
    for (std::size_t k = 0; k < r.size(); ++k) ASSERT_TRUE(std::isfinite(r[k])) << "row " << i;
    peak = std::max(peak, std::hypot(r[dev], r[dev + 1], r[dev + 2]));
  }
  EXPECT_LE(peak, 7.9 + 1e-9);
  EXPECT_GT(peak, 0.05);  // the force still reached the device
}

}  // namespace
