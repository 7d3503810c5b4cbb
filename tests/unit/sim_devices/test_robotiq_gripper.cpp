#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <utility>

#include "core/sim/devices/robotiq_gripper.hpp"

using namespace drawerbench::sim;

namespace {

using Contacts = std::array<std::optional<double>, 3>;
const Contacts kNothing{};

// Output bytes (requests).
constexpr int kAction = 0, kOptions = 1, kPRA = 3, kSPA = 4, kFRA = 5, kPRB = 6, kSPB = 7, kFRB = 8,
              kPRC = 9, kSPC = 10, kFRC = 11;
constexpr std::uint8_t kAct = 0x01, kGto = 0x08, kAtr = 0x10, kIcf = 0x04;

RobotiqGripperOptions fast() {
  RobotiqGripperOptions o;
  o.activation_time_s = 0.1;
  o.mode_change_time_s = 0.05;
  return o;
}

// Sets some output bytes (others keep their value) and writes all 8 registers, as a client does.
void set(RobotiqGripper& g, std::initializer_list<std::pair<int, std::uint8_t>> bytes) {
  auto out = g.output_bytes();
  for (const auto& [i, v] : bytes) out[static_cast<std::size_t>(i)] = v;
  std::array<std::uint16_t, RobotiqGripper::kRegisterCount> regs{};
  for (std::size_t r = 0; r < regs.size(); ++r) {
    regs[r] = static_cast<std::uint16_t>((out[2 * r] << 8) | out[2 * r + 1]);
  }
  g.write_output_registers(0, regs.data(), RobotiqGripper::kRegisterCount);
}

void run(RobotiqGripper& g, int steps, const Contacts& contacts = kNothing, double dt = 0.01) {
  for (int i = 0; i < steps; ++i) g.step(dt, contacts);
}

int imc(const RobotiqGripper& g) { return (g.input_bytes()[0] >> 4) & 3; }
int sta(const RobotiqGripper& g) { return (g.input_bytes()[0] >> 6) & 3; }
int gto(const RobotiqGripper& g) { return (g.input_bytes()[0] >> 3) & 1; }
int gmod(const RobotiqGripper& g) { return (g.input_bytes()[0] >> 1) & 3; }

void activate(RobotiqGripper& g) {
  set(g, {{kAction, kAct}});
  run(g, 10);  // 0.1 s at 10 ms
  ASSERT_TRUE(g.activated());
}

// Activated, then "go" with finger A's bytes (all fingers follow them).
void close_all(RobotiqGripper& g, std::uint8_t position, std::uint8_t speed, std::uint8_t force) {
  set(g, {{kAction, kAct | kGto}, {kPRA, position}, {kSPA, speed}, {kFRA, force}});
}

}  // namespace

TEST(RobotiqGripper, StartsInResetWithStatusZero) {
  RobotiqGripper g(fast());
  const auto in = g.input_bytes();
  EXPECT_EQ(in[0], 0);
  EXPECT_EQ(in[1], 0);
  EXPECT_EQ(in[2], 0);
  EXPECT_FALSE(g.activated());
  EXPECT_EQ(g.mode(), GripperMode::kBasic);
  EXPECT_EQ(g.fault(), 0);
  EXPECT_FALSE(g.holding_object());
  run(g, 20);
  EXPECT_FALSE(g.activated());
  EXPECT_EQ(g.input_bytes()[0], 0);
}

TEST(RobotiqGripper, ActivationKeepsImcOneForTheActivationTimeInSteps) {
  RobotiqGripper g(fast());  // activation 0.1 s
  set(g, {{kAction, kAct}});
  // At once: gACT = 1, gIMC = 1 (0x11, the manual's "activation not completed" reading).
  EXPECT_EQ(g.input_bytes()[0], 0x11);
  EXPECT_FALSE(g.activated());
  run(g, 9);  // 0.09 s
  EXPECT_EQ(imc(g), 1);
  EXPECT_FALSE(g.activated());
  run(g, 1);  // 0.10 s
  EXPECT_EQ(imc(g), 3);
  EXPECT_TRUE(g.activated());
  EXPECT_EQ(g.input_bytes()[0], 0x31);  // the manual's "activation completed" reading
  EXPECT_EQ(g.input_bytes()[1], 0x00);
  EXPECT_EQ(g.fault(), 0);
}

TEST(RobotiqGripper, DefaultActivationTimeIsOneSecond) {
  RobotiqGripper g;  // 1.0 s
  set(g, {{kAction, kAct}});
  run(g, 124, kNothing, 0.008);  // 0.992 s at 125 Hz
  EXPECT_EQ(imc(g), 1);
  run(g, 1, kNothing, 0.008);  // 1.000 s
  EXPECT_TRUE(g.activated());
}

TEST(RobotiqGripper, ActivationOpensTheFingersFully) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 200, 255, 0);
  run(g, 100);
  ASSERT_DOUBLE_EQ(g.finger_positions()[0], 200.0);
  // Reset: status 0, the fingers hold where they are.
  set(g, {{kAction, 0}});
  EXPECT_EQ(g.input_bytes()[0], 0);
  EXPECT_EQ(g.input_bytes()[1], 0);
  run(g, 50);
  EXPECT_DOUBLE_EQ(g.finger_positions()[1], 200.0);
  EXPECT_EQ(g.input_bytes()[7], 200);  // gPOB still reports the held position
  // Rising rACT: activation opens them over the activation time.
  set(g, {{kAction, kAct}});
  run(g, 5);
  const auto half = g.finger_positions();
  EXPECT_GT(half[0], 0.0);
  EXPECT_LT(half[0], 200.0);
  EXPECT_EQ(imc(g), 1);
  run(g, 5);
  EXPECT_TRUE(g.activated());
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 0.0);
}

TEST(RobotiqGripper, ActionBeforeActivationFaultsUntilActivationStarts) {
  RobotiqGripper g(fast());
  set(g, {{kAction, kGto}, {kPRA, 255}});
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultNotActivated);
  EXPECT_EQ(g.input_bytes()[2], 0x07);
  run(g, 20);
  EXPECT_EQ(g.fault(), 0x07);
  EXPECT_FALSE(g.activated());
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 0.0);  // nothing moved
  // Setting rACT starts the activation and clears 0x07; with rGTO still set the action waits
  // for the activation to complete (0x05).
  set(g, {{kAction, kAct | kGto}});
  EXPECT_NE(g.fault(), 0x07);
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultActivationDelayed);
  run(g, 10);
  EXPECT_TRUE(g.activated());
  EXPECT_EQ(g.fault(), 0);
}

TEST(RobotiqGripper, FaultClearsWhenActivationStartsWithoutGo) {
  RobotiqGripper g(fast());
  set(g, {{kAction, kGto}});
  ASSERT_EQ(g.fault(), 0x07);
  set(g, {{kAction, 0}});
  EXPECT_EQ(g.fault(), 0x07);  // latched until the activation starts
  set(g, {{kAction, kAct}});
  EXPECT_EQ(g.fault(), 0);
}

TEST(RobotiqGripper, ClosingOnAnObjectStopsEachFingerAtItsContact) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 128);  // full speed: 300 counts/s, 3 counts per 10 ms step
  const Contacts object{100.0, 110.0, 120.0};
  EXPECT_EQ(sta(g), 0);  // moving at once
  run(g, 33, object);    // 99 counts
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 99.0);
  EXPECT_EQ(g.object_status()[0], 0);
  EXPECT_FALSE(g.holding_object());
  run(g, 1, object);  // A reaches 100
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 100.0);
  EXPECT_EQ(g.object_status()[0], 2);
  EXPECT_EQ(g.object_status()[1], 0);
  EXPECT_EQ(sta(g), 0);  // B and C still move
  run(g, 10, object);
  const auto p = g.finger_positions();
  EXPECT_DOUBLE_EQ(p[0], 100.0);
  EXPECT_DOUBLE_EQ(p[1], 110.0);
  EXPECT_DOUBLE_EQ(p[2], 120.0);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{2, 2, 2}));
  EXPECT_EQ(sta(g), 2);  // all stopped before the request
  EXPECT_TRUE(g.holding_object());
  const double force = 15.0 + 45.0 * 128.0 / 255.0;
  EXPECT_NEAR(g.grip_force_n(), force, 1e-9);
  const auto in = g.input_bytes();
  EXPECT_EQ(in[3], 255);                                // gPRA echo
  EXPECT_EQ(in[4], 100);                                // gPOA
  EXPECT_EQ(in[5], std::lround(255.0 * force / 60.0));  // gCUA proportional to the force
  EXPECT_EQ(in[8], in[5]);
  // The fingers stay on the object.
  run(g, 50, object);
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 100.0);
  EXPECT_TRUE(g.holding_object());
}

TEST(RobotiqGripper, ReproducesTheManualsGripCompletedReading) {
  // Manual, "grip is completed": 09 03 10 B9 EA 00 FF BC 00 00 C1 00 00 BD 00 00 89 00 00
  // (currents aside: this model reports a contact current proportional to the force).
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 0xFF, 0xFF, 0xFF);
  run(g, 100, Contacts{188.0, 193.0, 189.0});
  const auto in = g.input_bytes();
  EXPECT_EQ(in[0], 0xB9);
  EXPECT_EQ(in[1], 0xEA);
  EXPECT_EQ(in[2], 0x00);
  EXPECT_EQ(in[3], 0xFF);
  EXPECT_EQ(in[4], 0xBC);
  EXPECT_EQ(in[6], 0x00);  // gPRB echoes rPRB (0), not the general request
  EXPECT_EQ(in[7], 0xC1);
  EXPECT_EQ(in[9], 0x00);
  EXPECT_EQ(in[10], 0xBD);
  EXPECT_EQ(in[12], 0x00);
  EXPECT_EQ(in[13], 0x89);
  EXPECT_EQ(in[14], 0x00);
  EXPECT_EQ(in[15], 0x00);
}

TEST(RobotiqGripper, ClosingOnNothingReachesTheRequest) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  run(g, 85);  // 255 counts at 3 per step
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 255.0);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{3, 3, 3}));
  EXPECT_EQ(sta(g), 3);
  EXPECT_FALSE(g.holding_object());
  EXPECT_DOUBLE_EQ(g.grip_force_n(), 0.0);
  EXPECT_EQ(g.input_bytes()[5], 0);  // no current at rest
}

TEST(RobotiqGripper, ObjectBeyondTheRequestIsNotTouched) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 90, 255, 255);
  run(g, 50, Contacts{100.0, 100.0, 100.0});
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{3, 3, 3}));
  EXPECT_FALSE(g.holding_object());
}

TEST(RobotiqGripper, OneFingerOnTheObjectIsNotAHold) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  run(g, 100, Contacts{100.0, std::nullopt, std::nullopt});
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{2, 3, 3}));
  EXPECT_EQ(sta(g), 1);  // one or two fingers stopped early
  EXPECT_FALSE(g.holding_object());
  EXPECT_DOUBLE_EQ(g.grip_force_n(), 0.0);

  RobotiqGripper two(fast());
  activate(two);
  close_all(two, 255, 255, 0);
  run(two, 100, Contacts{100.0, 120.0, std::nullopt});
  EXPECT_EQ(sta(two), 1);
  EXPECT_TRUE(two.holding_object());
  EXPECT_DOUBLE_EQ(two.grip_force_n(), 15.0);  // rFRA = 0: minimum force
}

TEST(RobotiqGripper, SpeedFollowsRsp) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 0, 0);  // 60 counts/s
  run(g, 1, kNothing, 0.1);
  EXPECT_NEAR(g.finger_positions()[0], 6.0, 1e-12);
  close_all(g, 255, 255, 0);  // 300 counts/s
  run(g, 1, kNothing, 0.1);
  EXPECT_NEAR(g.finger_positions()[0], 36.0, 1e-12);
}

TEST(RobotiqGripper, WithoutIndividualControlAllFingersFollowFingerA) {
  RobotiqGripper g(fast());
  activate(g);
  set(g, {{kAction, kAct | kGto},
          {kPRA, 150},
          {kSPA, 255},
          {kFRA, 0},
          {kPRB, 10},
          {kSPB, 0},
          {kPRC, 40},
          {kSPC, 0}});
  run(g, 100);
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 150.0);
  EXPECT_EQ(g.input_bytes()[6], 10);  // gPRB still echoes rPRB
  EXPECT_EQ(g.input_bytes()[9], 40);
}

TEST(RobotiqGripper, IndividualControlGivesFingersBAndCTheirOwnBytes) {
  RobotiqGripper g(fast());
  activate(g);
  set(g, {{kOptions, kIcf},
          {kAction, kAct | kGto},
          {kPRA, 200},
          {kSPA, 255},
          {kFRA, 255},
          {kPRB, 50},
          {kSPB, 0},
          {kFRB, 0},
          {kPRC, 120},
          {kSPC, 255},
          {kFRC, 0}});
  run(g, 1, kNothing, 0.1);
  const auto p = g.finger_positions();
  EXPECT_NEAR(p[0], 30.0, 1e-12);  // 300 counts/s
  EXPECT_NEAR(p[1], 6.0, 1e-12);   // rSPB = 0: 60 counts/s
  EXPECT_NEAR(p[2], 30.0, 1e-12);
  run(g, 100);
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 200.0);
  EXPECT_DOUBLE_EQ(g.finger_positions()[1], 50.0);
  EXPECT_DOUBLE_EQ(g.finger_positions()[2], 120.0);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{3, 3, 3}));
  // Each finger's current uses its own force byte when in contact.
  RobotiqGripper h(fast());
  activate(h);
  set(h, {{kOptions, kIcf},
          {kAction, kAct | kGto},
          {kPRA, 255},
          {kSPA, 255},
          {kFRA, 255},
          {kPRB, 255},
          {kSPB, 255},
          {kFRB, 0},
          {kPRC, 255},
          {kSPC, 255},
          {kFRC, 0}});
  run(h, 100, Contacts{80.0, 80.0, 80.0});
  EXPECT_EQ(h.input_bytes()[5], 255);                           // 60 N of 60 N
  EXPECT_EQ(h.input_bytes()[8], std::lround(255.0 * 15 / 60));  // 15 N
}

TEST(RobotiqGripper, OpeningLeavesTheObject) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  const Contacts object{100.0, 100.0, 100.0};
  run(g, 100, object);
  ASSERT_TRUE(g.holding_object());
  close_all(g, 0, 255, 255);
  EXPECT_EQ(sta(g), 0);  // the new request reads "moving" at once
  EXPECT_FALSE(g.holding_object());
  run(g, 100, object);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{3, 3, 3}));
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 0.0);
}

TEST(RobotiqGripper, StopKeepsTheObjectAndTheFingers) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 100);
  const Contacts object{100.0, 100.0, 100.0};
  run(g, 100, object);
  ASSERT_TRUE(g.holding_object());
  set(g, {{kAction, kAct}, {kPRA, 0}});  // rGTO = 0 (and a new request that is not acted on)
  EXPECT_EQ(gto(g), 0);
  run(g, 50, object);
  EXPECT_TRUE(g.holding_object());
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 100.0);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{0, 0, 0}));  // only meaningful with gGTO
  EXPECT_EQ(sta(g), 0);
}

TEST(RobotiqGripper, ObjectMovingAwayLetsTheFingerCloseFurther) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  run(g, 100, Contacts{100.0, 100.0, 100.0});
  ASSERT_TRUE(g.holding_object());
  run(g, 100, kNothing);  // nothing in the way any more
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 255.0);
  EXPECT_FALSE(g.holding_object());
  EXPECT_EQ(sta(g), 3);
}

TEST(RobotiqGripper, ModeChangeNeedsGoAndKeepsImcTwoForItsTime) {
  RobotiqGripper g(fast());  // mode change 0.05 s
  activate(g);
  // rMOD alone (no rGTO) changes nothing yet.
  set(g, {{kAction, kAct | (1 << 1)}});
  EXPECT_EQ(imc(g), 3);
  EXPECT_EQ(gmod(g), 1);  // gMOD echoes rMOD
  run(g, 10);
  EXPECT_EQ(g.mode(), GripperMode::kBasic);
  // With rGTO: mode change, gIMC = 2, gGTO = 0, fault 0x06 while it lasts.
  set(g, {{kAction, kAct | (1 << 1) | kGto}, {kPRA, 100}, {kSPA, 255}});
  EXPECT_EQ(imc(g), 2);
  EXPECT_EQ(gto(g), 0);
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultModeChangeDelayed);
  EXPECT_FALSE(g.activated());
  run(g, 4);
  EXPECT_EQ(imc(g), 2);
  EXPECT_EQ(g.mode(), GripperMode::kBasic);
  run(g, 1);
  EXPECT_EQ(imc(g), 3);
  EXPECT_EQ(g.mode(), GripperMode::kPinch);
  EXPECT_DOUBLE_EQ(g.scissor_position(), RobotiqGripper::scissor_position_for(GripperMode::kPinch));
  EXPECT_EQ(g.input_bytes()[13], 220);
  EXPECT_EQ(g.fault(), 0);
  // Then the action proceeds.
  run(g, 50);
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 100.0);
  EXPECT_EQ(sta(g), 3);
}

TEST(RobotiqGripper, ActivationEndsInTheRequestedMode) {
  RobotiqGripper g(fast());
  set(g, {{kAction, kAct | (2 << 1)}});  // activate into wide mode
  run(g, 10);
  ASSERT_TRUE(g.activated());
  EXPECT_EQ(g.mode(), GripperMode::kWide);
  EXPECT_DOUBLE_EQ(g.scissor_position(), RobotiqGripper::scissor_position_for(GripperMode::kWide));
  // A mode requested during an activation is changed to after it.
  RobotiqGripper h(fast());
  set(h, {{kAction, kAct}});
  run(h, 5);
  set(h, {{kAction, kAct | (1 << 1) | kGto}});
  run(h, 5);
  EXPECT_EQ(h.mode(), GripperMode::kBasic);
  run(h, 1);
  EXPECT_EQ(imc(h), 2);
  run(h, 5);
  EXPECT_EQ(h.mode(), GripperMode::kPinch);
  EXPECT_TRUE(h.activated());
}

TEST(RobotiqGripper, ModeChangeOpensAHeldObject) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  const Contacts object{100.0, 100.0, 100.0};
  run(g, 100, object);
  ASSERT_TRUE(g.holding_object());
  set(g, {{kAction, kAct | (2 << 1) | kGto}});  // wide
  run(g, 5, object);
  EXPECT_EQ(g.mode(), GripperMode::kWide);
  EXPECT_FALSE(g.holding_object());
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 0.0);
}

TEST(RobotiqGripper, ScissorModeGripsWithTheScissorAxis) {
  RobotiqGripper g(fast());
  activate(g);
  set(g, {{kAction, kAct | (3 << 1) | kGto}, {kPRA, 0}, {kSPA, 255}});
  run(g, 5);
  ASSERT_EQ(g.mode(), GripperMode::kScissor);
  EXPECT_DOUBLE_EQ(g.scissor_position(), 0.0);
  set(g, {{kPRA, 150}});
  run(g, 100);
  EXPECT_DOUBLE_EQ(g.scissor_position(), 150.0);
  EXPECT_DOUBLE_EQ(g.finger_positions()[0], 0.0);  // the fingers hold
  EXPECT_EQ(sta(g), 3);
  EXPECT_EQ((g.input_bytes()[1] >> 6) & 3, 3);  // gDTS
}

TEST(RobotiqGripper, AutomaticReleaseOpensAllFingersAndNeedsAReset) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  const Contacts object{100.0, 100.0, 100.0};
  run(g, 100, object);
  ASSERT_TRUE(g.holding_object());
  set(g, {{kAction, kAct | kGto | kAtr}});
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultAutoReleaseInProgress);
  EXPECT_EQ(imc(g), 0);
  run(g, 1, object);  // slowly: minimum speed, 0.6 counts per step
  EXPECT_NEAR(g.finger_positions()[0], 99.4, 1e-9);
  EXPECT_FALSE(g.holding_object());
  run(g, 200, object);
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 0.0);
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultAutoReleaseCompleted);
  EXPECT_FALSE(g.activated());
  // Clearing rATR alone does not bring it back; a reset and an activation do.
  set(g, {{kAction, kAct | kGto}});
  run(g, 20);
  EXPECT_FALSE(g.activated());
  EXPECT_EQ(g.fault(), 0x0F);
  set(g, {{kAction, 0}});
  EXPECT_EQ(g.fault(), 0);
  set(g, {{kAction, kAct}});
  run(g, 10);
  EXPECT_TRUE(g.activated());
}

TEST(RobotiqGripper, ReleaseObjectOpensTheFingersAndClearsTheHold) {
  RobotiqGripper g(fast());
  activate(g);
  close_all(g, 255, 255, 255);
  run(g, 100, Contacts{100.0, 100.0, 100.0});
  ASSERT_TRUE(g.holding_object());
  g.release_object();
  EXPECT_FALSE(g.holding_object());
  EXPECT_DOUBLE_EQ(g.grip_force_n(), 0.0);
  for (double p : g.finger_positions()) EXPECT_DOUBLE_EQ(p, 0.0);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{0, 0, 0}));  // moving towards the request
  // The object is gone: the fingers close to the request.
  run(g, 100);
  EXPECT_EQ(g.object_status(), (std::array<int, 3>{3, 3, 3}));
  EXPECT_FALSE(g.holding_object());
}

TEST(RobotiqGripper, IdenticalCallSequencesGiveIdenticalResults) {
  const auto scenario = [](RobotiqGripper& g) {
    std::vector<std::array<std::uint8_t, 16>> trace;
    set(g, {{kAction, kAct}});
    for (int i = 0; i < 300; ++i) {
      if (i == 20) close_all(g, 255, 77, 201);
      if (i == 150) set(g, {{kOptions, kIcf}, {kPRB, 30}, {kSPB, 13}});
      if (i == 220) set(g, {{kAction, kAct | (1 << 1) | kGto}});
      const double dt = 0.004 + 0.001 * (i % 5);
      const Contacts c{i < 200 ? std::optional<double>(90.0 + 0.1 * i) : std::nullopt, 140.5,
                       std::nullopt};
      g.step(dt, c);
      trace.push_back(g.input_bytes());
    }
    return std::make_pair(trace, g.finger_positions());
  };
  RobotiqGripper a(fast()), b(fast());
  const auto ra = scenario(a);
  const auto rb = scenario(b);
  EXPECT_EQ(ra.first, rb.first);
  EXPECT_EQ(ra.second, rb.second);  // bit for bit
}

TEST(RobotiqGripper, RegistersAreBigEndianBytePairs) {
  RobotiqGripper g(fast());
  const std::array<std::uint16_t, 3> regs{0x0900, 0x00FF, 0xFFFF};
  g.write_output_registers(0, regs.data(), 3);
  const auto out = g.output_bytes();
  EXPECT_EQ(out[0], 0x09);
  EXPECT_EQ(out[1], 0x00);
  EXPECT_EQ(out[2], 0x00);
  EXPECT_EQ(out[3], 0xFF);
  EXPECT_EQ(out[4], 0xFF);
  EXPECT_EQ(out[5], 0xFF);
  EXPECT_EQ(g.output_registers()[1], 0x00FF);
  const auto in = g.input_bytes();
  const auto inr = g.input_registers();
  for (std::size_t r = 0; r < inr.size(); ++r) {
    EXPECT_EQ(inr[r], (in[2 * r] << 8) | in[2 * r + 1]);
  }
  // A write from register 1 leaves register 0 alone.
  const std::uint16_t v = 0x0080;
  g.write_output_registers(1, &v, 1);
  EXPECT_EQ(g.output_registers()[0], 0x0900);
  EXPECT_EQ(g.output_bytes()[3], 0x80);
}

TEST(RobotiqGripper, RegisterAccessOutsideZeroToSevenThrows) {
  RobotiqGripper g(fast());
  const std::array<std::uint16_t, 9> v{};
  EXPECT_THROW(g.write_output_registers(-1, v.data(), 1), std::out_of_range);
  EXPECT_THROW(g.write_output_registers(0, v.data(), 9), std::out_of_range);
  EXPECT_THROW(g.write_output_registers(7, v.data(), 2), std::out_of_range);
  EXPECT_THROW(g.write_output_registers(8, v.data(), 1), std::out_of_range);
  EXPECT_THROW(g.write_output_registers(0, v.data(), -1), std::out_of_range);
  EXPECT_THROW(g.write_output_registers(0, nullptr, 1), std::invalid_argument);
  EXPECT_NO_THROW(g.write_output_registers(7, v.data(), 1));
  EXPECT_NO_THROW(g.write_output_registers(8, v.data(), 0));
  const std::array<std::uint8_t, 17> b{};
  EXPECT_THROW(g.write_output_bytes(0, b.data(), 17), std::out_of_range);
  EXPECT_THROW(g.write_output_bytes(15, b.data(), 2), std::out_of_range);
  EXPECT_NO_THROW(g.write_output_bytes(15, b.data(), 1));
}

TEST(RobotiqGripper, BadStepInputsThrow) {
  RobotiqGripper g(fast());
  EXPECT_THROW(g.step(-0.001, kNothing), std::invalid_argument);
  EXPECT_THROW(g.step(std::nan(""), kNothing), std::invalid_argument);
  EXPECT_THROW(g.step(0.01, Contacts{std::nan(""), std::nullopt, std::nullopt}),
               std::invalid_argument);
  EXPECT_NO_THROW(g.step(0.0, kNothing));
}

TEST(RobotiqGripper, BadOptionsThrow) {
  RobotiqGripperOptions o;
  o.activation_time_s = -1.0;
  EXPECT_THROW(RobotiqGripper{o}, std::invalid_argument);
  o = {};
  o.max_speed_counts_per_s = 10.0;  // below the minimum
  EXPECT_THROW(RobotiqGripper{o}, std::invalid_argument);
  o = {};
  o.max_force_n = 0.0;
  EXPECT_THROW(RobotiqGripper{o}, std::invalid_argument);
}

TEST(RobotiqGripper, AnInjectedFaultIsReportedAndTheFingersHoldStill) {
  RobotiqGripper g(fast());
  activate(g);
  const auto before = g.input_bytes();
  const auto fingers = g.finger_positions();
  g.inject_fault(0x0D);  // the manual's "activation fault"
  close_all(g, 255, 255, 100);
  run(g, 100);
  EXPECT_EQ(g.fault(), 0x0D);
  const auto after = g.input_bytes();
  for (int i : {4, 7, 10, 13}) EXPECT_EQ(after[i], before[i]) << "position byte " << i;
  EXPECT_EQ(g.finger_positions(), fingers);
  // Cleared: the request goes through again.
  g.inject_fault(RobotiqGripper::kFaultNone);
  run(g, 200);
  EXPECT_EQ(g.fault(), RobotiqGripper::kFaultNone);
  EXPECT_GT(g.finger_positions()[0], fingers[0] + 100.0);  // finger A closed
}
