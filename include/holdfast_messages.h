/*
 * GENERATED from the Rust definitions in shared-types (src/messages.rs, src/ipc.rs)
 * by src/layout.rs. Do not edit: change the Rust, then run
 *     cargo run -p shared-types --example gen_bindings
 * A test (external_bindings_are_generated_from_the_rust_definitions) fails until you do.
 *
 * Holdfast's messages as C structs (layout = Rust #[repr(C)], asserted below), its
 * services with the settings Rust creates them with, and its constants. Units and frames:
 * see shared-types/src/messages.rs. HOLDFAST_TYPE_NAME_* is the payload type name iceoryx2
 * compares across processes.
 */
#ifndef HOLDFAST_MESSAGES_H
#define HOLDFAST_MESSAGES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#define HOLDFAST_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#define HOLDFAST_ALIGNOF(t) alignof(t)
extern "C" {
#else
#define HOLDFAST_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#define HOLDFAST_ALIGNOF(t) _Alignof(t)
#endif

#define HOLDFAST_PREFIX_ENV "HOLDFAST_IPC_PREFIX"
#define HOLDFAST_DEFAULT_PREFIX "holdfast_"
#define HOLDFAST_MAX_THRUSTERS 8
#define HOLDFAST_ALARM_SLOTS 8
#define HOLDFAST_LOOP_NAME_LEN 32
#define HOLDFAST_PARAM_NAME_LEN 64
#define HOLDFAST_PARAM_TEXT_LEN 192
/* Per-thruster flag words: thruster i is bit HOLDFAST_PER_THRUSTER_SHIFT + i. */
#define HOLDFAST_PER_THRUSTER_SHIFT 8

/* shared_types::messages::validity */
#define HOLDFAST_VALIDITY_POSITION 1u
#define HOLDFAST_VALIDITY_ATTITUDE 2u
#define HOLDFAST_VALIDITY_VELOCITY 4u
#define HOLDFAST_VALIDITY_STALE 8u
#define HOLDFAST_VALIDITY_ALL 7u

/* shared_types::messages::command_flags */
#define HOLDFAST_COMMAND_FLAGS_HOLDING 1u
#define HOLDFAST_COMMAND_FLAGS_RAMPING_DOWN 2u
#define HOLDFAST_COMMAND_FLAGS_ALARM 4u
#define HOLDFAST_COMMAND_FLAGS_DEAD_RECKONING 8u

/* shared_types::messages::feedback_flags */
#define HOLDFAST_FEEDBACK_FLAGS_ENABLED 1u
#define HOLDFAST_FEEDBACK_FLAGS_WATCHDOG_TRIPPED 2u
#define HOLDFAST_FEEDBACK_FLAGS_LINK_LOST 4u
#define HOLDFAST_FEEDBACK_FLAGS_CLAMPED 8u
#define HOLDFAST_FEEDBACK_FLAGS_THRUSTER_FAULT 16u
#define HOLDFAST_FEEDBACK_FLAGS_PLC_STATUS_INCONSISTENT 32u

/* shared_types::messages::external_stage */
#define HOLDFAST_EXTERNAL_STAGE_MOTION_CONTROLLER 0u
#define HOLDFAST_EXTERNAL_STAGE_ALLOCATOR 1u

/* shared_types::messages::setpoint_refusal */
#define HOLDFAST_SETPOINT_REFUSAL_NONE 0u
#define HOLDFAST_SETPOINT_REFUSAL_MALFORMED 1u
#define HOLDFAST_SETPOINT_REFUSAL_TOO_FAR 2u
#define HOLDFAST_SETPOINT_REFUSAL_ABSURD_HEADING 3u

/* shared_types::messages::parameter_change_op */
#define HOLDFAST_PARAMETER_CHANGE_OP_SET 1u
#define HOLDFAST_PARAMETER_CHANGE_OP_RESET_ALARMS 2u

/* shared_types::messages::param_op */
#define HOLDFAST_PARAM_OP_DESCRIBE 0u
#define HOLDFAST_PARAM_OP_GET 1u
#define HOLDFAST_PARAM_OP_SET 2u
#define HOLDFAST_PARAM_OP_RESET_ALARMS 3u

/* shared_types::messages::param_status */
#define HOLDFAST_PARAM_STATUS_OK 0u
#define HOLDFAST_PARAM_STATUS_REJECTED 1u
#define HOLDFAST_PARAM_STATUS_UNKNOWN_NAME 2u
#define HOLDFAST_PARAM_STATUS_BAD_REQUEST 3u

/* shared_types::messages::param_kind */
#define HOLDFAST_PARAM_KIND_NUMBER 0u
#define HOLDFAST_PARAM_KIND_CHOICE 1u

/* shared_types::messages::thruster_op */
#define HOLDFAST_THRUSTER_OP_STATUS 0u
#define HOLDFAST_THRUSTER_OP_ENABLE 1u
#define HOLDFAST_THRUSTER_OP_DISABLE 2u
#define HOLDFAST_THRUSTER_OP_RESET 3u

/* shared_types::messages::SetpointMode */
#define HOLDFAST_SETPOINT_MODE_STANDBY 0u
#define HOLDFAST_SETPOINT_MODE_POSITION_HOLD 1u

/* shared_types::messages::StateSource */
#define HOLDFAST_STATE_SOURCE_UNKNOWN 0u
#define HOLDFAST_STATE_SOURCE_SIMULATOR 1u
#define HOLDFAST_STATE_SOURCE_BASIN 2u

/* shared_types::messages::InputState */
#define HOLDFAST_INPUT_STATE_NO_STATE 0u
#define HOLDFAST_INPUT_STATE_MEASURED 1u
#define HOLDFAST_INPUT_STATE_DEAD_RECKONING 2u
#define HOLDFAST_INPUT_STATE_HOLDING 3u
#define HOLDFAST_INPUT_STATE_RAMPING_DOWN 4u
#define HOLDFAST_INPUT_STATE_STOPPED 5u

/* shared_types::messages::MessageHeader: 32 bytes, aligned to 8. */
typedef struct HoldfastMessageHeader {
    uint64_t seq;
    double vessel_time_s;
    uint64_t host_time_ns;
    uint64_t source_time_ns;
} HoldfastMessageHeader;
#define HOLDFAST_TYPE_NAME_MESSAGE_HEADER "shared_types::messages::MessageHeader"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastMessageHeader) == 32, "size of MessageHeader as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastMessageHeader) == 8, "alignment of MessageHeader as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastMessageHeader, seq) == 0, "offset of MessageHeader.seq as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastMessageHeader, vessel_time_s) == 8, "offset of MessageHeader.vessel_time_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastMessageHeader, host_time_ns) == 16, "offset of MessageHeader.host_time_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastMessageHeader, source_time_ns) == 24, "offset of MessageHeader.source_time_ns as in Rust");

/* shared_types::messages::VesselState: 136 bytes, aligned to 8. */
typedef struct HoldfastVesselState {
    HoldfastMessageHeader header;
    double eta[6];
    double nu[6];
    uint32_t validity;
    uint32_t source;
} HoldfastVesselState;
#define HOLDFAST_TYPE_NAME_VESSEL_STATE "shared_types::messages::VesselState"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastVesselState) == 136, "size of VesselState as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastVesselState) == 8, "alignment of VesselState as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastVesselState, header) == 0, "offset of VesselState.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastVesselState, eta) == 32, "offset of VesselState.eta as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastVesselState, nu) == 80, "offset of VesselState.nu as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastVesselState, validity) == 128, "offset of VesselState.validity as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastVesselState, source) == 132, "offset of VesselState.source as in Rust");

/* shared_types::messages::ThrustCommand: 176 bytes, aligned to 8. */
typedef struct HoldfastThrustCommand {
    HoldfastMessageHeader header;
    uint64_t controller_cycle;
    uint32_t thruster_count;
    uint32_t flags;
    double thrust_n[8];
    double azimuth_rad[8];
} HoldfastThrustCommand;
#define HOLDFAST_TYPE_NAME_THRUST_COMMAND "shared_types::messages::ThrustCommand"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastThrustCommand) == 176, "size of ThrustCommand as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastThrustCommand) == 8, "alignment of ThrustCommand as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, header) == 0, "offset of ThrustCommand.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, controller_cycle) == 32, "offset of ThrustCommand.controller_cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, thruster_count) == 40, "offset of ThrustCommand.thruster_count as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, flags) == 44, "offset of ThrustCommand.flags as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, thrust_n) == 48, "offset of ThrustCommand.thrust_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrustCommand, azimuth_rad) == 112, "offset of ThrustCommand.azimuth_rad as in Rust");

/* shared_types::messages::ThrusterFeedback: 376 bytes, aligned to 8. */
typedef struct HoldfastThrusterFeedback {
    HoldfastMessageHeader header;
    uint32_t thruster_count;
    uint32_t flags;
    double commanded_thrust_n[8];
    double commanded_azimuth_rad[8];
    double thrust_n[8];
    double azimuth_rad[8];
    double rpm[8];
    uint64_t command_host_ns;
    uint64_t written_ns;
} HoldfastThrusterFeedback;
#define HOLDFAST_TYPE_NAME_THRUSTER_FEEDBACK "shared_types::messages::ThrusterFeedback"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastThrusterFeedback) == 376, "size of ThrusterFeedback as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastThrusterFeedback) == 8, "alignment of ThrusterFeedback as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, header) == 0, "offset of ThrusterFeedback.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, thruster_count) == 32, "offset of ThrusterFeedback.thruster_count as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, flags) == 36, "offset of ThrusterFeedback.flags as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, commanded_thrust_n) == 40, "offset of ThrusterFeedback.commanded_thrust_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, commanded_azimuth_rad) == 104, "offset of ThrusterFeedback.commanded_azimuth_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, thrust_n) == 168, "offset of ThrusterFeedback.thrust_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, azimuth_rad) == 232, "offset of ThrusterFeedback.azimuth_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, rpm) == 296, "offset of ThrusterFeedback.rpm as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, command_host_ns) == 360, "offset of ThrusterFeedback.command_host_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterFeedback, written_ns) == 368, "offset of ThrusterFeedback.written_ns as in Rust");

/* shared_types::messages::Setpoint: 64 bytes, aligned to 8. */
typedef struct HoldfastSetpoint {
    HoldfastMessageHeader header;
    double x_m;
    double y_m;
    double psi_rad;
    uint32_t mode;
    uint32_t _reserved;
} HoldfastSetpoint;
#define HOLDFAST_TYPE_NAME_SETPOINT "shared_types::messages::Setpoint"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastSetpoint) == 64, "size of Setpoint as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastSetpoint) == 8, "alignment of Setpoint as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, header) == 0, "offset of Setpoint.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, x_m) == 32, "offset of Setpoint.x_m as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, y_m) == 40, "offset of Setpoint.y_m as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, psi_rad) == 48, "offset of Setpoint.psi_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, mode) == 56, "offset of Setpoint.mode as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastSetpoint, _reserved) == 60, "offset of Setpoint._reserved as in Rust");

/* shared_types::messages::ControllerTelemetry: 384 bytes, aligned to 8. */
typedef struct HoldfastControllerTelemetry {
    HoldfastMessageHeader header;
    uint64_t cycle;
    double eta_desired[3];
    double eta_desired_rate[3];
    double tau_demanded[3];
    double tau_achieved[3];
    double allocation_slack[3];
    uint32_t allocation_status;
    uint32_t allocation_iterations;
    uint64_t compute_time_ns;
    uint64_t wake_lateness_ns;
    uint64_t deadline_misses;
    uint32_t reference_filter;
    uint32_t motion_controller;
    uint32_t allocator;
    uint32_t alarms;
    uint64_t parameter_revision;
    double setpoint[3];
    uint32_t mode;
    uint32_t state_fresh;
    double state_age_s;
    uint32_t estimator;
    uint32_t input_state;
    uint32_t rejected_setpoints;
    uint32_t last_setpoint_refusal;
    double alarm_latched_at_s[8];
    uint64_t stage_ns[6];
} HoldfastControllerTelemetry;
#define HOLDFAST_TYPE_NAME_CONTROLLER_TELEMETRY "shared_types::messages::ControllerTelemetry"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastControllerTelemetry) == 384, "size of ControllerTelemetry as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastControllerTelemetry) == 8, "alignment of ControllerTelemetry as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, header) == 0, "offset of ControllerTelemetry.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, cycle) == 32, "offset of ControllerTelemetry.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, eta_desired) == 40, "offset of ControllerTelemetry.eta_desired as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, eta_desired_rate) == 64, "offset of ControllerTelemetry.eta_desired_rate as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, tau_demanded) == 88, "offset of ControllerTelemetry.tau_demanded as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, tau_achieved) == 112, "offset of ControllerTelemetry.tau_achieved as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, allocation_slack) == 136, "offset of ControllerTelemetry.allocation_slack as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, allocation_status) == 160, "offset of ControllerTelemetry.allocation_status as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, allocation_iterations) == 164, "offset of ControllerTelemetry.allocation_iterations as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, compute_time_ns) == 168, "offset of ControllerTelemetry.compute_time_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, wake_lateness_ns) == 176, "offset of ControllerTelemetry.wake_lateness_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, deadline_misses) == 184, "offset of ControllerTelemetry.deadline_misses as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, reference_filter) == 192, "offset of ControllerTelemetry.reference_filter as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, motion_controller) == 196, "offset of ControllerTelemetry.motion_controller as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, allocator) == 200, "offset of ControllerTelemetry.allocator as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, alarms) == 204, "offset of ControllerTelemetry.alarms as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, parameter_revision) == 208, "offset of ControllerTelemetry.parameter_revision as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, setpoint) == 216, "offset of ControllerTelemetry.setpoint as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, mode) == 240, "offset of ControllerTelemetry.mode as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, state_fresh) == 244, "offset of ControllerTelemetry.state_fresh as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, state_age_s) == 248, "offset of ControllerTelemetry.state_age_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, estimator) == 256, "offset of ControllerTelemetry.estimator as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, input_state) == 260, "offset of ControllerTelemetry.input_state as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, rejected_setpoints) == 264, "offset of ControllerTelemetry.rejected_setpoints as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, last_setpoint_refusal) == 268, "offset of ControllerTelemetry.last_setpoint_refusal as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, alarm_latched_at_s) == 272, "offset of ControllerTelemetry.alarm_latched_at_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerTelemetry, stage_ns) == 336, "offset of ControllerTelemetry.stage_ns as in Rust");

/* shared_types::messages::StateEstimate: 200 bytes, aligned to 8. */
typedef struct HoldfastStateEstimate {
    HoldfastMessageHeader header;
    uint64_t cycle;
    double eta[3];
    double nu[3];
    double bias[3];
    double wave[3];
    double innovation[3];
    double wave_omega_rad_s;
    double force_input[3];
    uint32_t estimator;
    uint32_t input_state;
} HoldfastStateEstimate;
#define HOLDFAST_TYPE_NAME_STATE_ESTIMATE "shared_types::messages::StateEstimate"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastStateEstimate) == 200, "size of StateEstimate as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastStateEstimate) == 8, "alignment of StateEstimate as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, header) == 0, "offset of StateEstimate.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, cycle) == 32, "offset of StateEstimate.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, eta) == 40, "offset of StateEstimate.eta as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, nu) == 64, "offset of StateEstimate.nu as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, bias) == 88, "offset of StateEstimate.bias as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, wave) == 112, "offset of StateEstimate.wave as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, innovation) == 136, "offset of StateEstimate.innovation as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, wave_omega_rad_s) == 160, "offset of StateEstimate.wave_omega_rad_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, force_input) == 168, "offset of StateEstimate.force_input as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, estimator) == 192, "offset of StateEstimate.estimator as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStateEstimate, input_state) == 196, "offset of StateEstimate.input_state as in Rust");

/* shared_types::messages::EnvironmentTruth: 280 bytes, aligned to 8. */
typedef struct HoldfastEnvironmentTruth {
    HoldfastMessageHeader header;
    double wave_hs_m;
    double wave_tp_s;
    double wave_direction_rad;
    double wind_speed_m_s;
    double wind_direction_rad;
    double current_speed_m_s;
    double current_direction_rad;
    double tau_wave_first_order[6];
    double tau_wave_drift[6];
    double tau_wind[6];
    double tau_current[6];
} HoldfastEnvironmentTruth;
#define HOLDFAST_TYPE_NAME_ENVIRONMENT_TRUTH "shared_types::messages::EnvironmentTruth"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastEnvironmentTruth) == 280, "size of EnvironmentTruth as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastEnvironmentTruth) == 8, "alignment of EnvironmentTruth as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, header) == 0, "offset of EnvironmentTruth.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, wave_hs_m) == 32, "offset of EnvironmentTruth.wave_hs_m as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, wave_tp_s) == 40, "offset of EnvironmentTruth.wave_tp_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, wave_direction_rad) == 48, "offset of EnvironmentTruth.wave_direction_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, wind_speed_m_s) == 56, "offset of EnvironmentTruth.wind_speed_m_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, wind_direction_rad) == 64, "offset of EnvironmentTruth.wind_direction_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, current_speed_m_s) == 72, "offset of EnvironmentTruth.current_speed_m_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, current_direction_rad) == 80, "offset of EnvironmentTruth.current_direction_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, tau_wave_first_order) == 88, "offset of EnvironmentTruth.tau_wave_first_order as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, tau_wave_drift) == 136, "offset of EnvironmentTruth.tau_wave_drift as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, tau_wind) == 184, "offset of EnvironmentTruth.tau_wind as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastEnvironmentTruth, tau_current) == 232, "offset of EnvironmentTruth.tau_current as in Rust");

/* shared_types::messages::ControllerCycleInputs: 88 bytes, aligned to 8. */
typedef struct HoldfastControllerCycleInputs {
    HoldfastMessageHeader header;
    uint64_t cycle;
    uint64_t now_ns;
    uint64_t setpoint_seq;
    uint64_t feedback_seq;
    uint64_t wind_seq;
    uint64_t state_seq;
    uint32_t parameter_changes;
    uint32_t _reserved;
} HoldfastControllerCycleInputs;
#define HOLDFAST_TYPE_NAME_CONTROLLER_CYCLE_INPUTS "shared_types::messages::ControllerCycleInputs"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastControllerCycleInputs) == 88, "size of ControllerCycleInputs as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastControllerCycleInputs) == 8, "alignment of ControllerCycleInputs as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, header) == 0, "offset of ControllerCycleInputs.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, cycle) == 32, "offset of ControllerCycleInputs.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, now_ns) == 40, "offset of ControllerCycleInputs.now_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, setpoint_seq) == 48, "offset of ControllerCycleInputs.setpoint_seq as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, feedback_seq) == 56, "offset of ControllerCycleInputs.feedback_seq as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, wind_seq) == 64, "offset of ControllerCycleInputs.wind_seq as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, state_seq) == 72, "offset of ControllerCycleInputs.state_seq as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, parameter_changes) == 80, "offset of ControllerCycleInputs.parameter_changes as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastControllerCycleInputs, _reserved) == 84, "offset of ControllerCycleInputs._reserved as in Rust");

/* shared_types::messages::ParameterChange: 192 bytes, aligned to 8. */
typedef struct HoldfastParameterChange {
    HoldfastMessageHeader header;
    uint64_t cycle;
    uint64_t revision;
    uint32_t op;
    uint32_t _reserved;
    double value;
    uint8_t name[64];
    uint8_t text[64];
} HoldfastParameterChange;
#define HOLDFAST_TYPE_NAME_PARAMETER_CHANGE "shared_types::messages::ParameterChange"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastParameterChange) == 192, "size of ParameterChange as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastParameterChange) == 8, "alignment of ParameterChange as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, header) == 0, "offset of ParameterChange.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, cycle) == 32, "offset of ParameterChange.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, revision) == 40, "offset of ParameterChange.revision as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, op) == 48, "offset of ParameterChange.op as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, _reserved) == 52, "offset of ParameterChange._reserved as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, value) == 56, "offset of ParameterChange.value as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, name) == 64, "offset of ParameterChange.name as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParameterChange, text) == 128, "offset of ParameterChange.text as in Rust");

/* shared_types::messages::LoopHealth: 152 bytes, aligned to 8. */
typedef struct HoldfastLoopHealth {
    HoldfastMessageHeader header;
    uint8_t name[32];
    uint64_t period_ns;
    uint64_t cycles;
    uint64_t deadline_misses;
    uint64_t skipped_cycles;
    uint64_t lateness_p50_ns;
    uint64_t lateness_p99_ns;
    uint64_t lateness_max_ns;
    uint64_t compute_p50_ns;
    uint64_t compute_p99_ns;
    uint64_t compute_max_ns;
    uint64_t cycle_allocations;
} HoldfastLoopHealth;
#define HOLDFAST_TYPE_NAME_LOOP_HEALTH "shared_types::messages::LoopHealth"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastLoopHealth) == 152, "size of LoopHealth as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastLoopHealth) == 8, "alignment of LoopHealth as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, header) == 0, "offset of LoopHealth.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, name) == 32, "offset of LoopHealth.name as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, period_ns) == 64, "offset of LoopHealth.period_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, cycles) == 72, "offset of LoopHealth.cycles as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, deadline_misses) == 80, "offset of LoopHealth.deadline_misses as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, skipped_cycles) == 88, "offset of LoopHealth.skipped_cycles as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, lateness_p50_ns) == 96, "offset of LoopHealth.lateness_p50_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, lateness_p99_ns) == 104, "offset of LoopHealth.lateness_p99_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, lateness_max_ns) == 112, "offset of LoopHealth.lateness_max_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, compute_p50_ns) == 120, "offset of LoopHealth.compute_p50_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, compute_p99_ns) == 128, "offset of LoopHealth.compute_p99_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, compute_max_ns) == 136, "offset of LoopHealth.compute_max_ns as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastLoopHealth, cycle_allocations) == 144, "offset of LoopHealth.cycle_allocations as in Rust");

/* shared_types::messages::StageRequest: 904 bytes, aligned to 8. */
typedef struct HoldfastStageRequest {
    HoldfastMessageHeader header;
    uint64_t cycle;
    uint32_t stage;
    uint32_t thruster_count;
    double vessel_time_s;
    double step_s;
    double budget_s;
    double pose[3];
    uint32_t estimate_valid;
    uint32_t saturated;
    double eta_hat[3];
    double nu_hat[3];
    double bias_hat[3];
    double reference_position[3];
    double reference_velocity[3];
    double reference_acceleration[3];
    double setpoint[3];
    double inertia[3];
    double demand[3];
    uint32_t deselected;
    uint32_t reserved;
    double thrust_n[8];
    double azimuth_rad[8];
    double thrust_step_min_n[8];
    double thrust_step_max_n[8];
    double azimuth_step_min_rad[8];
    double azimuth_step_max_rad[8];
    double thruster_x_m[8];
    double thruster_y_m[8];
    double max_thrust_n[8];
} HoldfastStageRequest;
#define HOLDFAST_TYPE_NAME_STAGE_REQUEST "shared_types::messages::StageRequest"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastStageRequest) == 904, "size of StageRequest as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastStageRequest) == 8, "alignment of StageRequest as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, header) == 0, "offset of StageRequest.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, cycle) == 32, "offset of StageRequest.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, stage) == 40, "offset of StageRequest.stage as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thruster_count) == 44, "offset of StageRequest.thruster_count as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, vessel_time_s) == 48, "offset of StageRequest.vessel_time_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, step_s) == 56, "offset of StageRequest.step_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, budget_s) == 64, "offset of StageRequest.budget_s as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, pose) == 72, "offset of StageRequest.pose as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, estimate_valid) == 96, "offset of StageRequest.estimate_valid as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, saturated) == 100, "offset of StageRequest.saturated as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, eta_hat) == 104, "offset of StageRequest.eta_hat as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, nu_hat) == 128, "offset of StageRequest.nu_hat as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, bias_hat) == 152, "offset of StageRequest.bias_hat as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, reference_position) == 176, "offset of StageRequest.reference_position as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, reference_velocity) == 200, "offset of StageRequest.reference_velocity as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, reference_acceleration) == 224, "offset of StageRequest.reference_acceleration as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, setpoint) == 248, "offset of StageRequest.setpoint as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, inertia) == 272, "offset of StageRequest.inertia as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, demand) == 296, "offset of StageRequest.demand as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, deselected) == 320, "offset of StageRequest.deselected as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, reserved) == 324, "offset of StageRequest.reserved as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thrust_n) == 328, "offset of StageRequest.thrust_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, azimuth_rad) == 392, "offset of StageRequest.azimuth_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thrust_step_min_n) == 456, "offset of StageRequest.thrust_step_min_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thrust_step_max_n) == 520, "offset of StageRequest.thrust_step_max_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, azimuth_step_min_rad) == 584, "offset of StageRequest.azimuth_step_min_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, azimuth_step_max_rad) == 648, "offset of StageRequest.azimuth_step_max_rad as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thruster_x_m) == 712, "offset of StageRequest.thruster_x_m as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, thruster_y_m) == 776, "offset of StageRequest.thruster_y_m as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageRequest, max_thrust_n) == 840, "offset of StageRequest.max_thrust_n as in Rust");

/* shared_types::messages::StageReply: 200 bytes, aligned to 8. */
typedef struct HoldfastStageReply {
    HoldfastMessageHeader header;
    uint64_t cycle;
    uint32_t stage;
    uint32_t thruster_count;
    double tau[3];
    double thrust_n[8];
    double azimuth_rad[8];
} HoldfastStageReply;
#define HOLDFAST_TYPE_NAME_STAGE_REPLY "shared_types::messages::StageReply"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastStageReply) == 200, "size of StageReply as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastStageReply) == 8, "alignment of StageReply as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, header) == 0, "offset of StageReply.header as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, cycle) == 32, "offset of StageReply.cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, stage) == 40, "offset of StageReply.stage as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, thruster_count) == 44, "offset of StageReply.thruster_count as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, tau) == 48, "offset of StageReply.tau as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, thrust_n) == 72, "offset of StageReply.thrust_n as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastStageReply, azimuth_rad) == 136, "offset of StageReply.azimuth_rad as in Rust");

/* shared_types::messages::ParamRequest: 272 bytes, aligned to 8. */
typedef struct HoldfastParamRequest {
    uint32_t op;
    uint32_t index;
    double value;
    uint8_t name[64];
    uint8_t text[192];
} HoldfastParamRequest;
#define HOLDFAST_TYPE_NAME_PARAM_REQUEST "shared_types::messages::ParamRequest"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastParamRequest) == 272, "size of ParamRequest as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastParamRequest) == 8, "alignment of ParamRequest as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamRequest, op) == 0, "offset of ParamRequest.op as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamRequest, index) == 4, "offset of ParamRequest.index as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamRequest, value) == 8, "offset of ParamRequest.value as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamRequest, name) == 16, "offset of ParamRequest.name as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamRequest, text) == 80, "offset of ParamRequest.text as in Rust");

/* shared_types::messages::ParamResponse: 504 bytes, aligned to 8. */
typedef struct HoldfastParamResponse {
    uint32_t status;
    uint32_t kind;
    uint32_t count;
    uint32_t index;
    uint64_t revision;
    uint64_t applied_cycle;
    double value;
    double min;
    double max;
    uint8_t name[64];
    uint8_t text[192];
    uint8_t detail[192];
} HoldfastParamResponse;
#define HOLDFAST_TYPE_NAME_PARAM_RESPONSE "shared_types::messages::ParamResponse"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastParamResponse) == 504, "size of ParamResponse as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastParamResponse) == 8, "alignment of ParamResponse as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, status) == 0, "offset of ParamResponse.status as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, kind) == 4, "offset of ParamResponse.kind as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, count) == 8, "offset of ParamResponse.count as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, index) == 12, "offset of ParamResponse.index as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, revision) == 16, "offset of ParamResponse.revision as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, applied_cycle) == 24, "offset of ParamResponse.applied_cycle as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, value) == 32, "offset of ParamResponse.value as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, min) == 40, "offset of ParamResponse.min as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, max) == 48, "offset of ParamResponse.max as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, name) == 56, "offset of ParamResponse.name as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, text) == 120, "offset of ParamResponse.text as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastParamResponse, detail) == 312, "offset of ParamResponse.detail as in Rust");

/* shared_types::messages::ThrusterControlRequest: 8 bytes, aligned to 4. */
typedef struct HoldfastThrusterControlRequest {
    uint32_t op;
    uint32_t _reserved;
} HoldfastThrusterControlRequest;
#define HOLDFAST_TYPE_NAME_THRUSTER_CONTROL_REQUEST "shared_types::messages::ThrusterControlRequest"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastThrusterControlRequest) == 8, "size of ThrusterControlRequest as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastThrusterControlRequest) == 4, "alignment of ThrusterControlRequest as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlRequest, op) == 0, "offset of ThrusterControlRequest.op as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlRequest, _reserved) == 4, "offset of ThrusterControlRequest._reserved as in Rust");

/* shared_types::messages::ThrusterControlResponse: 216 bytes, aligned to 8. */
typedef struct HoldfastThrusterControlResponse {
    uint32_t status;
    uint32_t enable_requested;
    uint32_t link_up;
    uint32_t plc_status;
    uint64_t feedback_cycles;
    uint8_t detail[192];
} HoldfastThrusterControlResponse;
#define HOLDFAST_TYPE_NAME_THRUSTER_CONTROL_RESPONSE "shared_types::messages::ThrusterControlResponse"
HOLDFAST_STATIC_ASSERT(sizeof(HoldfastThrusterControlResponse) == 216, "size of ThrusterControlResponse as in Rust");
HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF(HoldfastThrusterControlResponse) == 8, "alignment of ThrusterControlResponse as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, status) == 0, "offset of ThrusterControlResponse.status as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, enable_requested) == 4, "offset of ThrusterControlResponse.enable_requested as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, link_up) == 8, "offset of ThrusterControlResponse.link_up as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, plc_status) == 12, "offset of ThrusterControlResponse.plc_status as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, feedback_cycles) == 16, "offset of ThrusterControlResponse.feedback_cycles as in Rust");
HOLDFAST_STATIC_ASSERT(offsetof(HoldfastThrusterControlResponse, detail) == 24, "offset of ThrusterControlResponse.detail as in Rust");

/* Topics: publish-subscribe services, each with its wake-up event <name>/ready. */
#define HOLDFAST_TOPIC_VESSEL_STATE "holdfast/vessel_state"
#define HOLDFAST_TOPIC_VESSEL_STATE_PAYLOAD HoldfastVesselState
#define HOLDFAST_TOPIC_VESSEL_STATE_HISTORY 32
#define HOLDFAST_TOPIC_VESSEL_STATE_BUFFER 64
#define HOLDFAST_TOPIC_VESSEL_STATE_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_VESSEL_STATE_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_VESSEL_STATE_MAX_NODES 32
#define HOLDFAST_TOPIC_VESSEL_STATE_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_VESSEL_STATE_READY "holdfast/vessel_state/ready"
#define HOLDFAST_TOPIC_VESSEL_STATE_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_VESSEL_STATE_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_VESSEL_STATE_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_THRUST_COMMAND "holdfast/thrust_command"
#define HOLDFAST_TOPIC_THRUST_COMMAND_PAYLOAD HoldfastThrustCommand
#define HOLDFAST_TOPIC_THRUST_COMMAND_HISTORY 32
#define HOLDFAST_TOPIC_THRUST_COMMAND_BUFFER 64
#define HOLDFAST_TOPIC_THRUST_COMMAND_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_THRUST_COMMAND_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_THRUST_COMMAND_MAX_NODES 32
#define HOLDFAST_TOPIC_THRUST_COMMAND_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_THRUST_COMMAND_READY "holdfast/thrust_command/ready"
#define HOLDFAST_TOPIC_THRUST_COMMAND_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_THRUST_COMMAND_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_THRUST_COMMAND_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK "holdfast/thruster_feedback"
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_PAYLOAD HoldfastThrusterFeedback
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_HISTORY 32
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_BUFFER 64
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_MAX_NODES 32
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_READY "holdfast/thruster_feedback/ready"
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_THRUSTER_FEEDBACK_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_SETPOINT "holdfast/setpoint"
#define HOLDFAST_TOPIC_SETPOINT_PAYLOAD HoldfastSetpoint
#define HOLDFAST_TOPIC_SETPOINT_HISTORY 16
#define HOLDFAST_TOPIC_SETPOINT_BUFFER 16
#define HOLDFAST_TOPIC_SETPOINT_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_SETPOINT_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_SETPOINT_MAX_NODES 32
#define HOLDFAST_TOPIC_SETPOINT_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_SETPOINT_READY "holdfast/setpoint/ready"
#define HOLDFAST_TOPIC_SETPOINT_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_SETPOINT_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_SETPOINT_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED "holdfast/setpoint_received"
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_PAYLOAD HoldfastSetpoint
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_HISTORY 32
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_BUFFER 64
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_MAX_NODES 32
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_READY "holdfast/setpoint_received/ready"
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_SETPOINT_RECEIVED_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY "holdfast/controller_telemetry"
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_PAYLOAD HoldfastControllerTelemetry
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_HISTORY 32
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_BUFFER 64
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_MAX_NODES 32
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_READY "holdfast/controller_telemetry/ready"
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_CONTROLLER_TELEMETRY_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_STATE_ESTIMATE "holdfast/state_estimate"
#define HOLDFAST_TOPIC_STATE_ESTIMATE_PAYLOAD HoldfastStateEstimate
#define HOLDFAST_TOPIC_STATE_ESTIMATE_HISTORY 32
#define HOLDFAST_TOPIC_STATE_ESTIMATE_BUFFER 64
#define HOLDFAST_TOPIC_STATE_ESTIMATE_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_STATE_ESTIMATE_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_STATE_ESTIMATE_MAX_NODES 32
#define HOLDFAST_TOPIC_STATE_ESTIMATE_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_STATE_ESTIMATE_READY "holdfast/state_estimate/ready"
#define HOLDFAST_TOPIC_STATE_ESTIMATE_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_STATE_ESTIMATE_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_STATE_ESTIMATE_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH "holdfast/environment_truth"
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_PAYLOAD HoldfastEnvironmentTruth
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_HISTORY 32
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_BUFFER 64
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_MAX_NODES 32
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_READY "holdfast/environment_truth/ready"
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_ENVIRONMENT_TRUTH_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_LOOP_HEALTH "holdfast/loop_health"
#define HOLDFAST_TOPIC_LOOP_HEALTH_PAYLOAD HoldfastLoopHealth
#define HOLDFAST_TOPIC_LOOP_HEALTH_HISTORY 4
#define HOLDFAST_TOPIC_LOOP_HEALTH_BUFFER 16
#define HOLDFAST_TOPIC_LOOP_HEALTH_MAX_PUBLISHERS 12
#define HOLDFAST_TOPIC_LOOP_HEALTH_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_LOOP_HEALTH_MAX_NODES 32
#define HOLDFAST_TOPIC_LOOP_HEALTH_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_LOOP_HEALTH_READY "holdfast/loop_health/ready"
#define HOLDFAST_TOPIC_LOOP_HEALTH_READY_MAX_NOTIFIERS 12
#define HOLDFAST_TOPIC_LOOP_HEALTH_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_LOOP_HEALTH_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS "holdfast/controller_cycle_inputs"
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_PAYLOAD HoldfastControllerCycleInputs
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_HISTORY 32
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_BUFFER 64
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_MAX_NODES 32
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_READY "holdfast/controller_cycle_inputs/ready"
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_CONTROLLER_CYCLE_INPUTS_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_PARAMETER_CHANGE "holdfast/parameter_change"
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_PAYLOAD HoldfastParameterChange
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_HISTORY 32
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_BUFFER 64
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_MAX_NODES 32
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_READY "holdfast/parameter_change/ready"
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_PARAMETER_CHANGE_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST "holdfast/stage/motion_controller/request"
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_PAYLOAD HoldfastStageRequest
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_HISTORY 0
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_BUFFER 4
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_MAX_NODES 32
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_READY "holdfast/stage/motion_controller/request/ready"
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_MOTION_STAGE_REQUEST_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY "holdfast/stage/motion_controller/reply"
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_PAYLOAD HoldfastStageReply
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_HISTORY 0
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_BUFFER 16
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_MAX_NODES 32
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_READY "holdfast/stage/motion_controller/reply/ready"
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_MOTION_STAGE_REPLY_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST "holdfast/stage/allocator/request"
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_PAYLOAD HoldfastStageRequest
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_HISTORY 0
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_BUFFER 4
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_MAX_NODES 32
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_READY "holdfast/stage/allocator/request/ready"
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REQUEST_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY "holdfast/stage/allocator/reply"
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_PAYLOAD HoldfastStageReply
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_HISTORY 0
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_BUFFER 16
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_MAX_PUBLISHERS 1
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_MAX_NODES 32
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_READY "holdfast/stage/allocator/reply/ready"
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_ALLOCATOR_STAGE_REPLY_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_BENCH_PING "holdfast/bench/ping"
#define HOLDFAST_TOPIC_BENCH_PING_PAYLOAD HoldfastVesselState
#define HOLDFAST_TOPIC_BENCH_PING_HISTORY 0
#define HOLDFAST_TOPIC_BENCH_PING_BUFFER 4
#define HOLDFAST_TOPIC_BENCH_PING_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_BENCH_PING_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_BENCH_PING_MAX_NODES 32
#define HOLDFAST_TOPIC_BENCH_PING_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_BENCH_PING_READY "holdfast/bench/ping/ready"
#define HOLDFAST_TOPIC_BENCH_PING_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_BENCH_PING_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_BENCH_PING_READY_MAX_NODES 32
#define HOLDFAST_TOPIC_BENCH_PONG "holdfast/bench/pong"
#define HOLDFAST_TOPIC_BENCH_PONG_PAYLOAD HoldfastVesselState
#define HOLDFAST_TOPIC_BENCH_PONG_HISTORY 0
#define HOLDFAST_TOPIC_BENCH_PONG_BUFFER 4
#define HOLDFAST_TOPIC_BENCH_PONG_MAX_PUBLISHERS 4
#define HOLDFAST_TOPIC_BENCH_PONG_MAX_SUBSCRIBERS 16
#define HOLDFAST_TOPIC_BENCH_PONG_MAX_NODES 32
#define HOLDFAST_TOPIC_BENCH_PONG_SAFE_OVERFLOW 1
#define HOLDFAST_TOPIC_BENCH_PONG_READY "holdfast/bench/pong/ready"
#define HOLDFAST_TOPIC_BENCH_PONG_READY_MAX_NOTIFIERS 4
#define HOLDFAST_TOPIC_BENCH_PONG_READY_MAX_LISTENERS 16
#define HOLDFAST_TOPIC_BENCH_PONG_READY_MAX_NODES 32

/* Request-response services. */
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS "holdfast/controller/parameters"
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_REQUEST HoldfastParamRequest
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_RESPONSE HoldfastParamResponse
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_MAX_CLIENTS 16
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_MAX_SERVERS 1
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_MAX_NODES 32
#define HOLDFAST_RPC_CONTROLLER_PARAMETERS_MAX_ACTIVE_REQUESTS_PER_CLIENT 32
#define HOLDFAST_RPC_THRUSTER_CONTROL "holdfast/gateway/thrusters"
#define HOLDFAST_RPC_THRUSTER_CONTROL_REQUEST HoldfastThrusterControlRequest
#define HOLDFAST_RPC_THRUSTER_CONTROL_RESPONSE HoldfastThrusterControlResponse
#define HOLDFAST_RPC_THRUSTER_CONTROL_MAX_CLIENTS 16
#define HOLDFAST_RPC_THRUSTER_CONTROL_MAX_SERVERS 1
#define HOLDFAST_RPC_THRUSTER_CONTROL_MAX_NODES 32
#define HOLDFAST_RPC_THRUSTER_CONTROL_MAX_ACTIVE_REQUESTS_PER_CLIENT 32

#ifdef __cplusplus
}
#endif

#endif /* HOLDFAST_MESSAGES_H */
