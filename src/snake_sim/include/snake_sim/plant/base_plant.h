/**
 * @file base_plant.h
 * @brief The simulated mobile base: a differential drive whose TRUE planar pose follows the two wheel motors.
 *
 * The plant is the physical base behind the two emulated RMD-L wheel drives (SPEC section 2: 660 x 500 x 255 mm,
 * v <= 1.0 m/s, omega <= 1.0 rad/s).  Sign convention (REP-103/105: x forward, y left, yaw counter-clockwise):
 *  - the right motor (id 2) drives the right wheel through the gear: omega_r = +speed_right / gear_ratio;
 *  - the left motor (id 1) is mounted MIRRORED: omega_l = -speed_left / gear_ratio, so a POSITIVE left motor speed
 *    drives the left wheel BACKWARDS.  Driving straight forward at v takes motor speeds (-v g / r, +v g / r).
 * Kinematics: v = r (omega_r + omega_l) / 2, omega = r (omega_r - omega_l) / separation.
 *
 * Slip: each wheel's ground speed is r omega_wheel (1 + e_wheel), e_wheel a first-order Gauss-Markov process
 * (standard deviation speed_std, correlation time correlation_time, exact discretisation per update, seeded); the
 * base also slides sideways at v_y = e_lat |v| (its own process, standard deviation lateral_std).  The wheel angles
 * are the rotation of the wheels themselves (what an encoder sees), without slip: odometry from them drifts from the
 * true pose as a real base's does.
 *
 * The pose in odom is integrated EXACTLY for a twist held constant over each dt (the SE(2) exponential: an arc, or
 * a straight line when omega = 0).  Not thread-safe; one instance per simulated base.
 */
#pragma once

#include <snake_sim/can/emulator_options.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

namespace snake_sim {
namespace plant {

/** @brief Wheel slip noise (all dimensionless ratios of the wheel speed). */
struct BaseSlipOptions {
  bool enabled = true;
  double speed_std = 0.02;          ///< per-wheel multiplicative ground speed error, standard deviation
  double lateral_std = 0.005;       ///< sideways slip speed / |v|, standard deviation
  double correlation_time = 0.01;   ///< s, of the Gauss-Markov slip processes
};

/** @brief Everything the base plant (and the sim_base_plant node) needs; SI units. */
struct BasePlantOptions {
  uint64_t seed = 1;                 ///< seed of the slip noise
  double rate = 100.0;               ///< Hz, update / publish rate of the sim_base_plant node
  double wheel_radius = 0.085;       ///< m (config/base.yaml base.wheels.radius)
  double wheel_separation = 0.420;   ///< m (config/base.yaml base.wheels.separation)
  double gear_ratio = 10.0;          ///< motor revolutions per wheel revolution
  int left_motor_id = 1;             ///< RMD id of the left (mirrored) wheel drive
  int right_motor_id = 2;            ///< RMD id of the right wheel drive
  double motor_max_speed = 7200.0 * 3.14159265358979323846 / 180.0;     ///< rad/s, given to the emulated motors
  double motor_acceleration = 10000.0 * 3.14159265358979323846 / 180.0;  ///< rad/s^2, given to the emulated motors
  BaseSlipOptions slip;

  /** @brief Throws snake_common::OptionsError (no file) naming the bad key, e.g. "sim_base_plant.wheels.radius_m". */
  void validate() const;
  /** @brief The same options with the slip noise switched off (the ideal base). */
  BasePlantOptions withoutErrors() const;
};

/**
 * @brief Loads and validates options from a YAML file (root key `sim_base_plant`, nothing else beside it).
 * @throws snake_common::OptionsError naming the file and the key (kind kFile when it cannot be read or parsed)
 */
BasePlantOptions loadBasePlantOptions(const std::string& path);

/** @brief Same, from YAML text (for tests); @p source names it in errors. */
BasePlantOptions parseBasePlantOptions(const std::string& yaml_text, const std::string& source = "<string>");

/**
 * @brief The wheel drives' emulator options: the motor model of @p motors (config/sim_motors.yaml) with the base's
 *        two motor ids, top speed and acceleration; no brake controller, no per-motor overrides, no faults.
 * @param plant the base plant options  @param motors the arm's emulator options as loaded (bus_uri is kept)
 */
can::EmulatorOptions wheelDriveEmulatorOptions(const BasePlantOptions& plant, can::EmulatorOptions motors);

/** @brief Planar pose in odom: position in m, yaw in rad (wrapped to (-pi, pi]). */
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

/** @brief The true state of the base after one update(). */
struct BaseState {
  double time = 0.0;                 ///< s, sum of the dt given to update()
  Pose2D pose;                       ///< TRUE pose of base_link in odom
  double distance = 0.0;             ///< m, true path length travelled
  double linear_velocity = 0.0;      ///< m/s, true forward speed over the last dt (with slip)
  double lateral_velocity = 0.0;     ///< m/s, true sideways (slip) speed over the last dt
  double angular_velocity = 0.0;     ///< rad/s, true yaw rate over the last dt (with slip)
  double left_wheel_angle = 0.0;     ///< rad, true left wheel rotation, positive = rolling forwards
  double right_wheel_angle = 0.0;    ///< rad, true right wheel rotation, positive = rolling forwards
  double left_wheel_speed = 0.0;     ///< rad/s, left wheel, positive = rolling forwards
  double right_wheel_speed = 0.0;    ///< rad/s, right wheel, positive = rolling forwards
};

/** @brief The differential-drive base plant. */
class BasePlant {
 public:
  /** @param options validated here (snake_common::OptionsError) */
  explicit BasePlant(const BasePlantOptions& options);

  /**
   * @brief Advances the plant by @p dt with the motor speeds held constant over it.
   * @param left_motor_speed true shaft speed of the left motor (id left_motor_id), rad/s, motor sign
   * @param right_motor_speed true shaft speed of the right motor (id right_motor_id), rad/s
   * @param dt s (>= 0; 0 changes nothing but the velocities)
   * @return the new state (also state())
   * @throws std::invalid_argument for a non-finite speed or a negative / non-finite dt
   */
  const BaseState& update(double left_motor_speed, double right_motor_speed, double dt);

  /** @brief The state of the last update() (at rest at the odom origin before the first). */
  const BaseState& state() const { return state_; }
  /** @brief Puts the base at @p pose (wheel angles and slip state are kept). */
  void setPose(const Pose2D& pose) { state_.pose = pose; }
  /** @brief The options in use. */
  const BasePlantOptions& options() const { return options_; }

  /**
   * @brief Motor speeds (left, right), rad/s, that drive the ideal base at @p v m/s and @p omega rad/s.
   * @param[out] left_motor_speed left motor speed (mirrored sign)
   * @param[out] right_motor_speed right motor speed
   */
  void motorSpeedsFor(double v, double omega, double* left_motor_speed, double* right_motor_speed) const;

  /**
   * @brief Exact pose after moving for @p dt with the body twist (v, v_y, omega) held constant (SE(2) exponential).
   */
  static Pose2D integrate(const Pose2D& start, double v, double v_y, double omega, double dt);

 private:
  double stepNoise(double previous, double std_dev, double dt);

  BasePlantOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  double slip_left_ = 0.0;
  double slip_right_ = 0.0;
  double slip_lateral_ = 0.0;
  BaseState state_;
};

}  // namespace plant
}  // namespace snake_sim
