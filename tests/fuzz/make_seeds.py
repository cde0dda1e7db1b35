#!/usr/bin/env python3
"""Writes the seed inputs of the two binary-input fuzz targets (sample_codec, pipeline).

Their inputs are read by tests/fuzz/fuzz_input.hpp (little-endian integers, in_range(lo, hi)
taking sizeof(T) bytes and reducing them modulo the span) in the order sample_codec_fuzz.cpp
and frame_script.cpp consume them; the helpers below mirror that order. Any input is valid for
the targets; these are starting points that already mean something (healthy flight, a bias
fault, a reboot, a clock step), so the fuzzer starts from deep in the pipeline.

    python3 tests/fuzz/make_seeds.py   # rewrites tests/fuzz/corpus/{sample_codec,pipeline}/
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def u8(v): return struct.pack('<B', v & 0xFF)
def i8(v): return struct.pack('<b', v)
def u16(v): return struct.pack('<H', v & 0xFFFF)
def i16(v): return struct.pack('<h', v)
def u32(v): return struct.pack('<I', v & 0xFFFFFFFF)
def i32(v): return struct.pack('<i', v)
def i64(v): return struct.pack('<q', v)
def rng32(v, lo): return u32(v - lo)          # in_range<int / uint32>(lo, hi)
def rng64(v, lo): return struct.pack('<Q', v - lo)  # in_range<int64>(lo, hi)


# ---- sample_codec -------------------------------------------------------------------------
def codec_sample(node, raw, node_time, counter, status=0, dt_us=10):
    """A node's sample frame: shape 0 (node id path), length 8."""
    payload = struct.pack('<i', raw) + struct.pack('<I', node_time)[:3] + u8((counter & 0xF) | (status << 4))
    return u8(0x00) + rng32(node, 1) + u8(0) + payload + i16(dt_us)


def codec_raw(id_, flags, data, dt_us=10):
    """Shape 4: any identifier; flags bit 0 ext, 1 rtr, 2 err, 3 fd."""
    out = u8(0x04) + u32(id_) + u8(len(data)) + u8(flags)
    if flags & 4:
        out += u16(id_ & 0x3FF)
    return out + bytes(data) + i16(dt_us)


def sample_codec_seeds():
    default_map = u8(0)
    yield 'node_samples', default_map + b''.join(
        codec_sample(k, 9_806_650 * (1 if k % 2 else -1), 10_000 * k, k) for k in range(1, 8))
    yield 'no_value_saturated', default_map + codec_sample(1, -2**31, 5, 1) + codec_sample(2, 2**31 - 1, 6, 2, status=1) \
        + codec_sample(3, 0, 7, 3, status=0x8)
    yield 'error_frames', default_map + codec_raw(0x004, 4, [0, 0x04, 0, 0, 0, 0, 0x60, 0]) \
        + codec_raw(0x004, 4, [0, 0x10, 0, 0, 0, 0, 0x80, 0]) + codec_raw(0x040, 4, [0] * 8) \
        + codec_raw(0x100, 4, [0] * 8) + codec_raw(0x004, 4, [0, 0x01, 0, 0, 0, 0, 0, 0])
    yield 'other_frames', default_map + codec_raw(0x12345678, 1, [1, 2, 3, 4]) + codec_raw(0x101, 2, []) \
        + codec_raw(0x101, 8, list(range(12))) + codec_raw(0x555, 0, [0] * 8)
    # A configured map: base 0x7F0, six nodes, node 2 overridden to 0x000.
    custom = u8(1) + u8(1) + u32(0x7F0) + rng32(6, 0) + struct.pack('<Q', 1) + rng32(2, -1) + u8(1) + u32(0)
    yield 'custom_map', custom + codec_sample(1, 1000, 1, 1) + codec_sample(2, 2000, 2, 2)


# ---- pipeline ----------------------------------------------------------------------------
def setup(nodes=7, rate_index=0, epoch_mode=0, detector=2, flat_index=0, noise_online=False, stale=2,
          two_sources=False, axes=None, budget_us=None):
    """pipeline_fuzz.cpp config_text(): a, b, the stale byte, then one byte per node's axis."""
    a = (nodes - 4) | (rate_index << 2) | (epoch_mode << 5) | (int(two_sources) << 7)
    b = int(budget_us is None) | (detector << 1) | (flat_index << 3) | (int(noise_online) << 5) \
        | (int(axes is not None) << 7)
    out = u8(a) + u8(b)
    if budget_us is not None:
        out += rng64(budget_us, 0)
    out += u8(stale - 1)
    if axes is not None:
        out += bytes(axes)  # axis_of(): 0 cone, 3 x, 4 y, 5 z, 6 [1,1,0], 7 diagonal, 8 near-x, ...
    return out


def node_clocks(nodes, start=1000):
    return b''.join(u32(start + 777 * k) for k in range(nodes))


def rounds(count, seed=1, faulty=0, kind=0, fault_mps2=0.0, silent=0, loss=0, jitter_ns=1_000_000,
           late_node=0, late_by=1, motion=(0, 0, 0)):
    return (u8(0) + rng32(count, 1) + u32(seed) + rng32(faulty, 0) + u8(kind) + i16(round(fault_mps2 * 1000))
            + u16(silent) + u8(loss) + rng64(jitter_ns, 0) + rng32(late_node, 0) + rng32(late_by, 1)
            + b''.join(i8(m) for m in motion))


def single(node, how, raw=0, flags=0):
    out = u8(4) + rng32(node, 1) + u8(how)
    if how % 4 == 3:
        out += i32(raw)
    return out + u8(flags) + rng64(0, 0)


def error_frame(cls, data, source=0):
    return u8(6) + u16(cls) + bytes(data) + u16(source)


def host_jump(how, amount):
    return u8(7) + u8(how) + rng64(amount, 0)


def node_change(node, how, value):
    out = u8(8) + rng32(node, 1) + u8(how)
    if how == 0:
        out += rng32(value, 0)
    elif how == 1:
        out += i16(value)
    else:
        out += i32(value)
    return out


def duplicate(count):
    return u8(9) + struct.pack('<Q', count - 1)  # in_range<size_t>: 8 bytes


def poll(after_ns):
    return u8(10) + rng64(after_ns, 0)


def reset(sensor):
    return u8(11) + rng32(sensor, -1)


def pipeline_seeds():
    s7 = setup() + node_clocks(7)
    yield 'healthy_static', s7 + rounds(64) + rounds(64, seed=2) + rounds(64, seed=3)
    yield 'healthy_moving', s7 + rounds(64, motion=(5, -3, 2)) + rounds(64, seed=9, motion=(-5, 3, -2))
    yield 'bias_then_reset', s7 + rounds(64) + rounds(64, seed=4, faulty=3, kind=0, fault_mps2=0.5) \
        + reset(2) + rounds(32, seed=5)
    yield 'stuck_sensor', setup(flat_index=3) + node_clocks(7) + rounds(64, faulty=5, kind=2) + rounds(20, seed=6)
    yield 'ramp_double', s7 + rounds(40) + rounds(64, seed=7, faulty=1, kind=1, fault_mps2=2.0) \
        + rounds(64, seed=8, faulty=6, kind=0, fault_mps2=-1.5)
    yield 'host_clock_steps', s7 + rounds(40) + host_jump(0, 1_500_000_000) + rounds(40, seed=2) \
        + host_jump(2, 86_400_000_000_000) + rounds(40, seed=3) + host_jump(4, 5_000_000_000) + rounds(10)
    yield 'reboot_and_drift', s7 + rounds(40) + node_change(2, 0, 50) + node_change(4, 1, 500) \
        + node_change(6, 2, -300_000) + rounds(64, seed=3) + node_change(1, 1, -20_000) + rounds(64, seed=4)
    yield 'flags_and_errors', s7 + rounds(20) + single(1, 3 | 0x04 | 0x10, raw=-2**31) \
        + single(2, 1 | 0x04 | 0x10, flags=0x10) + single(3, 0x04 | 0x10 | 2, flags=0x60) \
        + error_frame(0x004, [0, 0x10, 0, 0, 0, 0, 0x80, 0x80]) + error_frame(0x040, [0] * 8) \
        + rounds(20, seed=2) + error_frame(0x100, [0] * 8) + rounds(10)
    yield 'late_lost_duplicated', s7 + rounds(30) + rounds(50, seed=3, loss=40, late_node=4, late_by=3,
                                                           jitter_ns=6_000_000) + duplicate(8) + rounds(5) \
        + duplicate(3) + poll(500_000_000) + rounds(10)
    yield 'silent_nodes', s7 + rounds(30) + rounds(40, seed=2, silent=0b0010010) + poll(2_000_000_000) \
        + rounds(40, seed=3, silent=0b1111111) + rounds(20)
    yield 'four_nodes_epsa', setup(nodes=4, detector=0) + node_clocks(4) + rounds(64) \
        + rounds(64, seed=2, faulty=2, fault_mps2=1.0)
    yield 'five_nodes_modified_epsa_1khz', setup(nodes=5, rate_index=4, detector=1, noise_online=True) \
        + node_clocks(5) + rounds(64) + rounds(64, seed=2, faulty=4, fault_mps2=-0.8)
    yield 'two_sources', setup(two_sources=True) + node_clocks(7) + rounds(64) \
        + error_frame(0x040, [0] * 8, source=1) + rounds(40, seed=2, faulty=2, fault_mps2=0.7)
    yield 'configured_axes', setup(nodes=6, axes=[3, 4, 5, 6, 7, 9]) + node_clocks(6) + rounds(64) \
        + rounds(64, seed=3, faulty=4, fault_mps2=0.5)
    # The top of the range a candump log can hold: (INT64_MAX / 1e9 - 1) s + 999999999 ns.
    yield 'regress_host_time_at_the_top', setup(budget_us=1_000_000) + node_clocks(7) + rounds(20) + host_jump(4, (2**63 - 1) // 10**9 * 10**9 - 10**9 + 999_999_999 - 500_000_000) \
        + rounds(64, seed=2)
    # Axes x, y, z, (x+y)/sqrt2: no parity relation involves the third sensor; past the 2 s
    # clock settling its confidence was NaN.
    yield 'regress_unmonitored_sensor_nan_confidence', setup(nodes=4, axes=[3, 4, 5, 6]) + node_clocks(4) \
        + rounds(64) + rounds(64, seed=2) + rounds(64, seed=3) + rounds(64, seed=4) + rounds(32, seed=5)
    yield 'slow_epochs_half_rate', setup(rate_index=5, epoch_mode=2) + node_clocks(7) + rounds(30) \
        + rounds(30, seed=2, faulty=7, kind=3, fault_mps2=0.2)


def write(target, seeds):
    d = os.path.join(HERE, 'corpus', target)
    os.makedirs(d, exist_ok=True)
    for name, data in seeds:
        with open(os.path.join(d, name), 'wb') as f:
            f.write(data)


if __name__ == '__main__':
    write('sample_codec', sample_codec_seeds())
    write('pipeline', pipeline_seeds())
