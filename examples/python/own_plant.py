"""A plant of one's own in numpy, driven by anpc through the plant protocol (docs/python.md, "A
plant of your own"): a differential-drive robot whose wheels have inertia, whose motors lag and
whose tyres slip past what friction carries. The controllers know none of that: the identifier
learns it from the recipe's excitation on this plant, and anpc (through the identifier, and
through the nominal model) and linear MPC then track the paper's lemniscate on it behind the
scenario's torque limits and sensor. Last, a loop of one's own over the same plant and networks,
scored by anpc.metrics: it gives anpc.track's numbers.

    PYTHONPATH=build/python python3 examples/python/own_plant.py [OUT]

Exit code 3 when a run loses the robot.
"""

import math
import sys

import numpy as np

import anpc


class SlippingRobot:
    """A rigid body on two wheels (R at -y, L at +y) with inertia and first-order motors; each
    tyre pushes the ground with a force proportional to its slip speed, up to mu N."""

    substeps = 10  # poses within a sample that state() gives (the run checks between samples)
    STEP_S = 0.005  # integration step
    WHEEL_INERTIA = 2e-5  # [kg m^2]
    MOTOR_LAG_S = 0.03  # the motors' time constant
    TRACTION = 5.0  # force per slip speed [N / (m/s)]
    FRICTION = 0.6  # tyre on floor

    def __init__(self, settings):
        # The scenario's robot: the controllers' nominal model knows these, not the rest.
        self.m, self.inertia = settings.mass_kg, settings.inertia_kgm2
        self.half, self.r = settings.axle_length_m / 2, settings.wheel_radius_m
        self.most_force = self.FRICTION * self.m * 9.81 / 2
        self.reset((0.0, 0.0, 0.0))

    def reset(self, pose):
        self.pose = np.array(pose, dtype=float)
        self.v = self.w = 0.0
        self.wheels = np.zeros(2)  # speeds (R, L) [rad/s]
        self.motors = np.zeros(2)  # torques [N m]
        self.angles = np.zeros(2)
        self.poses = np.tile(self.pose, (self.substeps, 1))
        self.slip = 0.0

    def apply(self, torques, duration_s):
        steps = max(self.substeps, math.ceil(duration_s / self.STEP_S / self.substeps) *
                    self.substeps)
        h, per_pose = duration_s / steps, steps // self.substeps
        self.slip = 0.0
        for k in range(steps):
            self.motors += h / self.MOTOR_LAG_S * (torques - self.motors)
            ground = np.array([self.v - self.w * self.half, self.v + self.w * self.half])
            slip = self.r * self.wheels - ground
            force = np.clip(self.TRACTION * slip, -self.most_force, self.most_force)
            self.slip = max(self.slip, float(np.abs(slip).max()))
            self.wheels += h * (self.motors - self.r * force) / self.WHEEL_INERTIA
            self.angles += h * self.wheels
            self.v += h * force.sum() / self.m
            self.w += h * (force[1] - force[0]) * self.half / self.inertia
            self.pose[2] += h * self.w
            self.pose[:2] += h * self.v * np.array([math.cos(self.pose[2]),
                                                    math.sin(self.pose[2])])
            if (k + 1) % per_pose == 0:
                self.poses[(k + 1) // per_pose - 1] = self.pose

    def state(self):
        return {"pose": self.pose, "velocity": (self.v, self.w), "wheel_speeds": self.wheels,
                "wheel_angles": self.angles, "substep_poses": self.poses,
                "slip_mps": self.slip}


def main():
    d = anpc.Scenario.from_yaml("lemniscate").to_dict()
    # Within what the tyres carry (0.6 x 0.65 kg x g / 2 x 33 mm = 0.063 N m a wheel), and a
    # sensor with 2 mm of noise.
    d["torque_limits"] = {"right_Nm": 0.05, "left_Nm": 0.05}
    d["sensor"] = dict(d["sensor"], noise_std_position_m=0.002, noise_std_heading_rad=0.004)
    scenario = anpc.Scenario.from_dict(d)

    print("the paper's lemniscate on a robot in numpy that slips, with lagging motors "
          "(RMS after 10 s, x / y, mm):")
    lost = 0
    anpc_run = None
    for name, controller, options in (("anpc", "anpc", {}),
                                      ("anpc-nominal", "anpc", {"predictor": "nominal"}),
                                      ("linear-mpc", "linear-mpc", {})):
        if anpc_run is not None:  # the networks learnt on this plant already
            options.update(model=anpc_run.identifier, feedforward_model=anpc_run.feedforward)
        r = anpc.track(scenario, controller=controller, plant=SlippingRobot, **options)
        m = r.metrics
        rms = m["rms_after_transient"]
        print(f"  {name:<12} {1e3 * rms['x']:6.2f} / {1e3 * rms['y']:6.2f}   peak slip "
              f"{1e3 * m['peak_slip_speed_mps']:.1f} mm/s"
              + ("   LOST: " + m["tracking_lost"] if m["tracking_lost"] else ""))
        lost += m["tracking_lost"] is not None
        if name == "anpc":
            anpc_run = r
            check = m["identifier_check"]
            print(f"  {'':<12} identifier, {check['steps']} samples ahead: "
                  f"{1e3 * check['rms_position_error_m']:.2f} mm RMS")

    # A loop of one's own over the same plant and the networks anpc.track trained on it.
    settings = anpc.PlantSettings(scenario)
    plant = SlippingRobot(settings)
    sensor, reference = anpc.Sensor(scenario), anpc.Trajectory.of(scenario)
    controller = anpc.PredictiveController(scenario, model=anpc_run.identifier,
                                           feedforward_model=anpc_run.feedforward)
    ts, samples = scenario.sample_time_s, len(anpc_run.trajectory["t"])
    limits = np.array(settings.torque_limits)
    plant.reset(scenario.initial_pose)
    sensor.reset(plant.pose)
    columns = {k: [] for k in ("t", "x_r", "y_r", "theta_r", "x", "y", "theta", "tau_r", "tau_l")}
    last = np.zeros(2)
    for k in range(samples):
        measured, _ = sensor.measure(plant.pose, 0.0 if k == 0 else ts)
        tau, _ = controller.step(measured, reference.window(k, ts, controller.horizon + 1),
                                 t_s=k * ts, last_applied=last)
        last = np.clip(tau, -limits, limits)  # what the run's plant is given
        for key, value in zip(columns, (k * ts, *reference.pose(k * ts), *plant.pose, *last)):
            columns[key].append(value)
        plant.apply(last, ts)
    m = anpc.metrics({k: np.array(v) for k, v in columns.items()}, scenario)
    rms = m["rms_after_transient"]
    print(f"  own loop     {1e3 * rms['x']:6.2f} / {1e3 * rms['y']:6.2f}   (anpc.metrics of its "
          "arrays)")
    return 3 if lost or m["tracking_lost"] else 0


if __name__ == "__main__":
    sys.exit(main())
