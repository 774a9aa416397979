"""The DC gearmotor drive of every joint, as a System between the semi-active selector and the plant.

Electrical model per motor (SI, at the joint: k N is the torque constant through the gear, in
N*m/A = V*s/rad):
  V = i R + k N w                  terminal voltage, V; w the joint rate, rad/s
  tau_j = eta k N i    (tau_j w >= 0, the motor drives the joint)
  tau_j = k N i / eta  (tau_j w <  0, the joint back-drives the motor)
so the gear loses (1 - eta) of the power in whichever direction it flows.

What the plant gets. An uncompensated voltage drive (`motor.back_emf_compensated: false`) damps its
joint by b_e = (k N)^2 / R while it is enabled; SAP applies that part as the joint's damping, which
it integrates implicitly (`BipedDiagram.apply_driver_damping`), because on the light swing foot the
same torque fed back explicitly is unstable (b_e dt / I_foot >> 2). The drive's `actuation` output
is the rest: the enabled command u, so the joint torque the motor delivers is
tau_j = u - g b_e w (g the driver gain, 0 off .. 1 on). A compensated (torque) drive has b_e = 0.
The back-EMF damping at the joint is the identified figure b_e, through an ideal gear; the gear's
efficiency enters the current. Disabled (g = 0) is an open circuit (`motor.off_state: open`): no
torque, no current; or a shorted winding (`short`, short-brake): V = 0, i = -k N w / R, the joint
damped by b_e, the supply paying nothing (the brake's power heats the winding).

Supply saturation: |V| <= V_supply. A command that needs more is cut to the torque the supply
can give at that rate (a torque-speed line), so the drive never delivers more than the motor can.

Supply power by drive type (`motor.drive`):
  pwm_regenerative  V i (negative when the motor brakes into the supply)
  pwm               max(V i, 0) (an H-bridge whose supply takes nothing back)
  linear            V_supply |i| (a linear amplifier: the supply pays V_supply at the current drawn)
Standby (`motor.standby_current_A`): an enabled driver's electronics draw V_supply x that current
from the supply at any torque and rate, none when disabled; it is part of the drive loss.
Energy balance, per motor and instant: supply = i^2 R (copper) + tau_j w (mechanical, at the joint)
+ (k N w i - tau_j w) (gear loss) + (supply - V i) (drive loss).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake import symbolic
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, ValueProducer
from pydrake.systems.primitives import MatrixGain, Multiplexer, SymbolicVectorSystem, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.choices import DRIVES, must_be_one_of
from biped_drake.config import driver_damping_gain
from biped_drake.model.arrays import xp_of
from biped_drake.model.elementwise import NUMPY, SYMBOLIC
from biped_drake.model.leaf import PyLeafSystem

# the quantities of `drive_quantities`, in the order of the drive's `log` port
QUANTITIES = (
    "joint_torque",
    "current",
    "voltage",
    "supply_power",
    "copper_loss",
    "joint_power",
    "gear_loss",
    "drive_loss",
    "saturated",
)


def _supply_limited(u, w, gain, motor, xp):
    """`supply_limited_torque`'s rule in the operations `xp` (NUMPY or SYMBOLIC)."""
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    R = motor.winding_resistance_ohm
    eta = motor.gearbox_efficiency
    b_e = motor.back_emf_damping_Nms_per_rad
    d = 1.0 if motor.off_state == "short" else gain  # config.driver_damping_gain
    tau = u - d * b_e * w
    voltage = tau * xp.where(xp.greater_equal(tau * w, 0.0), 1.0 / (kN * eta), eta / kN) * R + kN * w
    limit = motor.supply_voltage_V
    over = xp.logical_and(xp.greater(gain, 0.0), xp.greater(xp.abs(voltage), limit * (1 + 1e-12)))
    # the torque at |V| = V_supply: tau = (+-V_s - k N w) k N eta^(+-1) / R, the eta of the
    # direction that torque has against w (the sign matters only where |V| > V_supply > 0)
    sign = xp.where(xp.greater(voltage, 0.0), 1.0, -1.0)
    tau_drive = (sign * limit - kN * w) * kN * eta / R
    tau_back = (sign * limit - kN * w) * kN / (eta * R)
    tau_lim = xp.where(xp.greater_equal(tau_drive * w, 0.0), tau_drive, tau_back)
    return xp.where(over, tau_lim + d * b_e * w, u), over


def supply_limited_torque(u, w, gain, motor):
    """The enabled command u (N*m) cut where the joint torque it gives, u - d b_e w (d the damping
    gain, `config.driver_damping_gain`), would need more than the supply voltage at joint rate w
    (rad/s); also returns where it was cut (bool)."""
    u, w, gain = (np.asarray(x, float) for x in (u, w, gain))
    return _supply_limited(u, w, gain, motor, NUMPY)


def enabled_command(gain, command, limit, xp=NUMPY):
    """The command a driver passes (N*m): gain (0 off .. 1 on) x command, cut at the motor's
    torque limit (N*m). The selector's rule and the drive's, one function."""
    return xp.minimum(xp.maximum(gain * command, -limit), limit)


def drive_actuation(command, gain, w, motor, limit, xp=NUMPY):
    """What a drive gives the plant (N*m): the enabled command cut at the supply voltage, and where
    it was cut; command (N*m), gain (0..1), joint rate w (rad/s), torque limit (N*m)."""
    return _supply_limited(enabled_command(gain, command, limit, xp), w, gain, motor, xp)


def lines_actuation(command, gain, w, motor, limit, xp=NUMPY):
    """`drive_actuation`'s actuation (N*m) as clamps between lines in w, fewer operations for a
    compiled rule; equal to it (to rounding where it cuts) for gains in [0, 1] and a torque limit
    0 <= L <= c_d (`lines_rule_holds`). The voltage the joint torque u - d b_e w needs rises with
    it at a fixed w, so |V| <= V_s is u in [lo(w), hi(w)], lo(w) = -hi(-w), hi made of two lines:
      drive  c_d + s_d w,  c_d = V_s k N eta / R,    s_d = d b_e - (k N)^2 eta / R
      back   c_b + s_b w,  c_b = V_s k N / (eta R),  s_b = d b_e - (k N)^2 / (eta R)
    hi is the drive line on 0 <= w <= V_s / (k N), below the back line there, and the back line
    elsewhere: it jumps from c_b down to c_d at w = 0, which cuts no command where L <= c_d. So
      u = clamp(clamp(u0, -c_d + s_d w, c_d + s_d w), -c_b + s_b w, c_b + s_b w)   (g > 0)
    at every w (elsewhere the drive line's cut is beyond L, or beyond the back line, which then
    cuts), u0 the enabled command; the drive line cuts nothing where s_d >= 0 (an uncompensated
    drive at g >= eta, or shorted) and is left out there; g = 0 cuts nothing. The rule's own test
    passes u0 where |V| is within 1e-12 V_s of V_s, these lines the limit."""
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    R, eta, Vs = motor.winding_resistance_ohm, motor.gearbox_efficiency, motor.supply_voltage_V
    db = (1.0 if motor.off_state == "short" else gain) * motor.back_emf_damping_Nms_per_rad
    u0 = enabled_command(gain, command, limit, xp)
    u, k_d = u0, kN * kN * eta / R
    if motor.off_state != "short" or db < k_d:  # s_d < 0 somewhere: the drive line, where it cuts
        c_d, p = Vs * kN * eta / R, (db - k_d) * w
        drive = xp.minimum(xp.maximum(u, p - c_d), p + c_d)
        u = drive if motor.off_state == "short" else xp.where(xp.less(db, k_d), drive, u)
    c_b, q = Vs * kN / (eta * R), (db - kN * kN / (eta * R)) * w
    return xp.where(xp.greater(gain, 0.0), xp.minimum(xp.maximum(u, q - c_b), q + c_b), u0)


def lines_rule_holds(motor, enable: PiecewisePolynomial, limit) -> bool:
    """Whether `lines_actuation` is the drive's rule for the gains `enable` (n_u rows): held
    constant (its derivative zero at each segment's start and middle, as a zero-order hold's), each
    gain in [0, 1], the gear's efficiency in (0, 1], every torque limit L (N*m) with
    0 <= L <= c_d = V_s k N eta / R, the stall torque through the driving gear."""
    times = np.asarray(enable.get_segment_times(), float)
    at = np.concatenate([times[:-1], 0.5 * (times[:-1] + times[1:])]) if np.isfinite(times).all() else [0.0]
    if enable.cols() != 1 or np.any(enable.derivative(1).vector_values(at) != 0):
        return False
    g = enable.vector_values(at)
    limit = np.asarray(limit, float)
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    c_d = motor.supply_voltage_V * kN * motor.gearbox_efficiency / motor.winding_resistance_ohm
    return bool(
        ((g >= 0) & (g <= 1)).all() and 0 < motor.gearbox_efficiency <= 1 and ((limit >= 0) & (limit <= c_d)).all()
    )


def amps_per_newton_metre(tau, w, motor):
    """Current per joint torque through the gear (A/(N*m)): 1 / (eta k N) where the motor drives
    (tau w >= 0), eta / (k N) where the joint back-drives it."""
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    eta = motor.gearbox_efficiency
    return np.where(np.asarray(tau) * np.asarray(w) >= 0, 1.0 / (kN * eta), eta / kN)


def supply_per_amp(voltage, current, motor):
    """lambda (V) with supply power = lambda i, by drive type: V where V i > 0 and 0 elsewhere
    (pwm), V (pwm_regenerative), V_supply sign(i) (linear)."""
    if motor.drive == "pwm_regenerative":
        return voltage
    if motor.drive == "pwm":
        return np.where(voltage * current > 0, voltage, 0.0)
    if motor.drive == "linear":
        return motor.supply_voltage_V * np.sign(current)
    raise ValueError(f"motor.drive = {motor.drive!r}: {must_be_one_of(DRIVES)}")


def _current_voltage(tau, w, motor):
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    current = tau * amps_per_newton_metre(tau, w, motor)
    return current, current * motor.winding_resistance_ohm + kN * w


def drive_quantities(tau, w, gain, motor) -> dict:
    """Electrical and mechanical quantities of motors delivering joint torque tau (N*m) at joint rate
    w (rad/s) with driver gain g (0 off .. 1 on), arrays of one shape: `QUANTITIES` (A, V, W)."""
    tau = np.asarray(tau, float)
    w = np.asarray(w, float)
    on = np.asarray(gain, float) > 0
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    current, _ = _current_voltage(tau, w, motor)
    if motor.count_no_load_current:  # a powered, turning motor's own friction, as a current
        current = current + np.where(on, np.sign(current) * motor.no_load_current_A, 0.0)
    if motor.off_state == "short":  # disabled: the winding shorted, V = 0, i = -k N w / R
        current = np.where(on, current, -kN * w / motor.winding_resistance_ohm)
    else:
        current = np.where(on, current, 0.0)  # disabled: open circuit
    voltage = np.where(on, current * motor.winding_resistance_ohm + kN * w, 0.0)
    electrical = voltage * current
    supply = supply_per_amp(voltage, current, motor) * current
    joint_power = tau * w
    if motor.off_state == "short":  # the brake's current flows in the winding, not from the supply
        supply = np.where(on, supply, 0.0)
    if motor.standby_current_A > 0:  # an enabled driver's electronics, at any torque and rate
        supply = supply + np.where(on, motor.supply_voltage_V * motor.standby_current_A, 0.0)
    return {
        "joint_torque": tau,
        "current": current,
        "voltage": voltage,
        "supply_power": supply,
        "copper_loss": current**2 * motor.winding_resistance_ohm,
        "joint_power": joint_power,
        "gear_loss": kN * w * current - joint_power,
        "drive_loss": supply - electrical,
        "saturated": np.zeros_like(tau),
    }


def smooth_supply_power(tau, w, motor, *, smoothing_W: float = 1e-3):
    """Supply power (W) of `drive_quantities` made smooth for a gradient-based optimizer: the gear's
    direction blended by tanh(tau w / smoothing_W), and max(V i, 0) of the pwm drive and |i| of
    the linear one by a softplus / hypot of that scale. Equal to it within about smoothing_W."""
    xp = xp_of(tau, w)
    kN = motor.torque_constant_Nm_per_A * motor.gear_ratio
    eta = motor.gearbox_efficiency
    s = 0.5 * (1.0 + xp.tanh(tau * w / smoothing_W))
    current = tau * (s / (kN * eta) + (1.0 - s) * eta / kN)
    p = (current * motor.winding_resistance_ohm + kN * w) * current
    if motor.drive == "pwm_regenerative":
        return p
    if motor.drive == "pwm":
        return smoothing_W * xp.logaddexp(0.0, p / smoothing_W)
    i_scale = smoothing_W / motor.supply_voltage_V
    return motor.supply_voltage_V * xp.sqrt(current**2 + i_scale**2)


@dc.dataclass
class DriveLog:
    """The drives' quantities over a run: each of `QUANTITIES` as (N, n_u)."""

    data: dict

    @classmethod
    def from_inputs(cls, command_gain_rate: np.ndarray, drive: "MotorDrive") -> "DriveLog":
        """From the logged `command_gain_rate` (N, 3 n_u) of `drive`, by the meter's rule."""
        rows = drive_rows(command_gain_rate, drive.motor, drive.effort_limits)
        return cls(dict(zip(QUANTITIES, rows)))

    def __getattr__(self, name):
        try:
            return self.data[name]
        except KeyError:
            raise AttributeError(name) from None


def MotorDrive(  # a System factory, named like the System it returns
    motor,
    *,
    v_index,
    num_positions: int,
    num_velocities: int,
    effort_limits=None,
    meter: bool = True,
    enable: PiecewisePolynomial | None = None,
) -> Diagram:
    """One DC gearmotor drive per actuator, vectorized (module docstring has the model).

    Inputs  `torque_command` (n_u, N*m: the controller's command), `enable` (n_u, driver gain
            0 off .. 1 on: the selector's), `plant_state` [q; v]. The enabled command is
            u = gain x command, cut at the motor's torque limit (`effort_limits`, N*m) and at the
            supply voltage (`drive_actuation`).
    Outputs `actuation` (n_u, N*m, to the plant; the back-EMF damping is the plant's joint damping),
            `joint_torque` (n_u, N*m delivered), `current` (A), `voltage` (V), `supply_power` (W),
            `log` (len(QUANTITIES) n_u: every quantity, for one logger).

    The plant reads `actuation` every step: `drive_actuation` compiled into a C++
    `SymbolicVectorSystem`, fed the joint rates by a `MatrixGain`. The electrical quantities come
    from a Python `DriveMeter`, which the plant never reads, so it runs only where they are read
    (a logger's period, or a port); it evaluates the same rule on floats. `meter=False` leaves it
    out, and those five outputs with it: a Python System costs every plant step (the simulator asks
    it for its witness functions), and a walk takes the quantities from its logged inputs
    (`DriveLog.from_inputs`). A plain Diagram
    (`builder.Build()`, with `.motor` and `.effort_limits`): a Python subclass built with
    `BuildInto` is never freed.

    `enable` given (the gains' trajectory, n_u rows): the drive plays it itself, a `TrajectorySource`
    (output `enable` in place of the input), and where `lines_rule_holds` it compiles
    `lines_actuation`, the same rule in fewer operations.
    """
    if motor.drive not in DRIVES:
        raise ValueError(f"motor.drive = {motor.drive!r}: {must_be_one_of(DRIVES)}")
    v_index = np.asarray(v_index, int)
    n = len(v_index)
    limit = np.full(n, np.inf) if effort_limits is None else np.asarray(effort_limits, dtype=float)
    select = np.zeros((n, num_positions + num_velocities))
    select[np.arange(n), num_positions + v_index] = 1.0
    command, gain, rate = (
        np.array([symbolic.Variable(f"{name}_{i}") for i in range(n)]) for name in ("command", "gain", "rate")
    )
    with np.errstate(invalid="ignore"):  # numpy reads stale FP flags after pydrake's operators
        if enable is not None and lines_rule_holds(motor, enable, limit):
            u = lines_actuation(command, gain, rate, motor, limit, SYMBOLIC)
        else:
            u, _ = drive_actuation(command, gain, rate, motor, limit, SYMBOLIC)
    builder = DiagramBuilder()
    rates = builder.AddNamedSystem("joint_rates", MatrixGain(select))
    inputs = builder.AddNamedSystem("command_gain_rate", Multiplexer([n, n, n]))
    actuation = builder.AddNamedSystem(
        "actuation", SymbolicVectorSystem(input=np.concatenate([command, gain, rate]), output=u)
    )
    builder.Connect(rates.get_output_port(), inputs.get_input_port(2))
    builder.Connect(inputs.get_output_port(), actuation.get_input_port())
    builder.ExportInput(inputs.get_input_port(0), "torque_command")
    if enable is None:
        builder.ExportInput(inputs.get_input_port(1), "enable")
    else:
        gains = builder.AddNamedSystem("enable", TrajectorySource(enable))
        builder.Connect(gains.get_output_port(), inputs.get_input_port(1))
        builder.ExportOutput(gains.get_output_port(), "enable")
    builder.ExportInput(rates.get_input_port(), "plant_state")
    builder.ExportOutput(actuation.get_output_port(), "actuation")
    builder.ExportOutput(inputs.get_output_port(), "command_gain_rate")
    if meter:
        drive_meter = builder.AddNamedSystem("meter", DriveMeter(motor, n, limit))
        builder.Connect(inputs.get_output_port(), drive_meter.get_input_port())
        for name in ("joint_torque", "current", "voltage", "supply_power", "log"):
            builder.ExportOutput(drive_meter.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.motor, diagram.effort_limits = motor, limit
    return diagram


class DriveMeter(PyLeafSystem):
    """The drives' electrical quantities (`drive_quantities`) from [command; gain; joint rate]
    (3 n_u): each of `QUANTITIES` as an output, and all of them as `log`."""

    def __init__(self, motor, n: int, limit: np.ndarray):
        super().__init__()
        self._motor, self._n, self._limit = motor, n, limit
        self.DeclareVectorInputPort("command_gain_rate", 3 * n)
        self._cache = self.DeclareCacheEntry(
            "quantities",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros((len(QUANTITIES), n))), calc=self._calc),
            {self.all_input_ports_ticket()},
        )
        for name in ("joint_torque", "current", "voltage", "supply_power"):
            row = QUANTITIES.index(name)
            self.DeclareVectorOutputPort(
                name, n, lambda c, o, row=row: o.SetFromVector(self._cache.Eval(c)[row]), {self._cache.ticket()}
            )
        self.DeclareVectorOutputPort(
            "log",
            len(QUANTITIES) * n,
            lambda c, o: o.SetFromVector(self._cache.Eval(c).ravel()),
            {self._cache.ticket()},
        )

    def _calc(self, context, value) -> None:
        value.set_value(drive_rows(self.get_input_port().Eval(context), self._motor, self._limit))


def drive_rows(command_gain_rate, motor, limit) -> np.ndarray:
    """`QUANTITIES` (len(QUANTITIES), ..., n_u) from drive inputs [command; gain; joint rate]
    (..., 3 n_u: N*m, 0..1, rad/s) of drives with torque limit `limit` (n_u, N*m)."""
    command, g, w = np.split(np.asarray(command_gain_rate, float), 3, axis=-1)
    u, cut = drive_actuation(command, g, w, motor, limit)
    tau = u - driver_damping_gain(motor, g) * motor.back_emf_damping_Nms_per_rad * w
    q = drive_quantities(tau, w, g, motor)
    q["saturated"] = cut.astype(float)
    return np.stack([q[name] for name in QUANTITIES])
