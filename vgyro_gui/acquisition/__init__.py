r"""Live acquisition: wire formats, the reader (its port drained by a process of its own), ring buffers, the
simulated device.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

acquisition (the Recorder writes recordings, crash-safe)

See issue 4: `Recorder`, `acquisition.protocol`, `acquisition.ring_buffer`, `acquisition.serial_source`,
`acquisition.simulated_device` (and `acquisition.live_session`: the source, ring buffer and recorder of a
  live session, Qt-free:
`LiveSession(choice, ring=None, capacity=)`, `start(recorder=None, gate=None)` (``gate(block) -> block |
  None``:
the part to record), `SourceChoice(port, settings, wire_format, rate_hz, frame_spec, format_options)`;
`LiveHistory(capacity, n).stats(window) -> (n, mean, 1-sigma)` of the frames in view, from block
sums (`acquisition.block_sums`); `acquisition.format_options`: `build_format(name, options,
frame_spec, extra)`, `OPTIONS`,
  `options_of(name)`,
the built-in formats' options for the CLI and the GUI alike). Across a reconnection the device time goes on
from the host clock (`SerialSource._device_time`): a gap in `t`, never a restart or a splice.

```python
# acquisition.ports
PortSettings(baud=115200, bytesize=8, parity="none", stopbits=1.0, rtscts=False, xonxoff=False)
    # frozen, DataError on bad values; .serial_kwargs() for serial.Serial, .to_dict() for JSON
available_ports() -> list[PortInfo]   # PortInfo(device, description, hwid, vid, pid, serial_number,
                                      #   manufacturer), .label for a menu: "PATH - DESC [VID:PID]"
# acquisition.ring_buffer (one writer thread; readers never block it, copies are always consistent)
RingBuffer(capacity=360_000, n_channels=3)
    .write(t, host_t, seq, rates)      # writer thread only
    .snapshot(last=None) -> Span       # NamedTuple (t, host_t, seq, rates) of copies, oldest first
    .since(index) -> Chunk             # Chunk(start, stop, span): frames after the first `index`
    .total_written, len(ring)          #   ones; pass chunk.stop next time (start > index: overrun)
FrameBlock(host_t, seq, rates, device_t=None, gap_before=None, aux=None)   # what on_frames receives;
    # aux (k, m): a frame description's other channels (acc m/s^2, temp degC, mag uT)
ReconnectGap(host_t_before, host_t_after, seq_before, seq_after, reason="reconnect")  # .missing
    # reason: "reconnect", "restart" (counter started again), "silence" (no frame for SILENCE_S = 1 s
    # more than the counter shows), "lost" (more lost than the counter tells); the step follows host time
# acquisition.serial_source
SerialSource(port, settings, fmt, ring=None, on_frames=None, *, rate_hz=100.0, retry_interval_s=1.0,
             drop_backlog=False, aux_ring=None, drain=False, drain_bytes=None)
    # drain: the port opened and read by a child process (acquisition.port_drain) into a shared ring
    # of drain_bytes (RING_BYTES, 32 MiB: 5 min of 1 kHz x 24), parsed on this thread; LiveSession
    # drains every real port (the GUI, vgyro record), the built-in simulated array stays in-process
    .start()    # opens the port (the child's hello): DeviceError at once if it cannot
    .stop()     # joins the thread, closes the port
    .state      # "connecting", "connected", "reconnecting", "stopped"
    .stats -> SourceStats(state, frames, dropped, parse_errors, checksum_errors, reconnects,
                          rate_hz, gaps, ..., lost_bytes, reader_restarts)  # drain: bytes a full
                          # ring threw away (their frames dropped too), children that died (replaced)
    .problem    # None, or one line: the draining child died, or no shared memory (read in-process)
    .diagnosis(now=None) -> LinkDiagnosis(bytes_received, parsed_share, since_bytes_s, since_frame_s,
                          no_valid_frames)  # no_valid_frames: bytes in the last 2 s (NO_FRAMES_S),
                          # no valid frame for 2 s; parsed_share = 1 - discarded / consumed bytes
    .raw_tail() -> (last TAP_BYTES=4096 bytes received, total received)   # any thread
    .send(data)  # write to the device (start commands); DeviceError when not open or it fails
    # fmt.n_gyros must equal ring.n_channels (ValueError at construction)
# acquisition.source_stats: SourceStats, LinkDiagnosis (also importable from serial_source)
# acquisition.port_drain (stdlib + pyserial only: all the child imports)
PortDrain(port, serial_kwargs, *, flush=False, capacity=RING_BYTES, retry_interval_s=1.0)
    .start() -> (opened host_t, flushed bytes)   # spawn context; DeviceError (port), OSError (no shm)
    .take() -> [Record(kind, host_t, data)]      # BYTES, BYTES_AFTER_LOSS, PORT_LOST, PORT_OPENED
    .send(data), .stop() -> records left (child joined, shared memory unlinked), .alive, .lost_bytes
ByteRing(buffer, capacity)   # one writer, one reader; never overwrites unread records: a full ring
                             # counts the bytes lost and marks the next (the parser resyncs there)
# acquisition.recorder
Recorder(path, n_gyros, rate_hz, fmt_name, port_settings, units="deg/s", force=False, port=None,
         gyro_names=None, aux_names=())   # names: a description's (default gyro1..N); aux columns
         # (acc*/temp*/mag*) after the gyros from each block's aux; sidecar aux_columns, aux_units
    .submit(block)      # cheap, any thread: pass it (or a wrapper) as SerialSource's on_frames
    .mark(label)        # operator marker in the sidecar
    .update_counters(**counts)   # the reader's parse_errors, checksum_errors, reconnects
    .close(complete=True, note=None)  # drains; sidecar complete/note (no frame: incomplete, noted);
                        # DataError naming the file, the error and the counters if a write failed
    .frames, .dropped, .seconds, .error, .measured_rate_hz (host clock, None before 1 s)
```

`seq` in the ring buffer, the blocks and the CSV is the device's counter unwrapped (it starts at the
first frame's number and keeps counting past the wrap; across an interruption longer than the
counter spans, the step congruent with the counter that best matches the host time is taken). `t` is
`(seq - first seq) / rate_hz`, or the device's time when the format carries one. The Recorder rejects
(counts as `rejected`) frames whose seq or t does not increase, so `t` is strictly increasing.
Sidecar `FILE.csv.json`: `units`, `data_type`, `rate_hz`, `n_gyros`, `columns`, `wire_format`, `port`,
`port_settings`, `seq` ("unwrapped"), `time_source` ("sequence"/"device"), `start_time` (ISO, first
frame), `created`, `complete` (false until `close`, and after an early stop), `note` (why it stopped
early), `seconds` (last t), `gaps` (reconnections, counter restarts, silences and losses of a second
or more: t/host_t/seq before and after, `missing`, `reconnect`, `reason`), `markers`
(`label`, `t`, `host_t`, `time`), `counters` (`frames`, `dropped`, `rejected`, plus the reader's).
CSV and sidecar are fsync'ed every 0.5 s (the sidecar by `io.outputs.replace_text`: atomic, in place
on a full disk). pyserial flushes a port's input when it opens it, so bytes
a device sent before the (re)open are lost: they show up as dropped frames, never silently.

```python
# acquisition.protocol (wire formats and frame descriptions: docs/wire_formats.md)
Frame(seq, rates, device_t=None, aux=())  # NamedTuple; rates tuple in deg/s, device_t in s or None
                                          # (unwrapped), aux: a description's other channels
AsciiFormat(delimiter=",", columns=None, checksum=False, device_time=False, units="deg/s", n_gyros=3,
            time_units="s", precision=None, seq_modulus=65536, max_line=1024)   # frozen; DataError
BinaryFormat(n_gyros=3, encoding="float32"|"int16"|"int32", scale=1.0, sync=b"\xa5\x5a")  # frozen
    fmt.name ("ascii"/"binary"), fmt.seq_modulus, fmt.n_gyros, fmt.encode(frame) -> bytes
format_from_name(name, **options) -> AsciiFormat | BinaryFormat          # DataError on bad name/option
format_from_spec(path) -> SpecFormat    # a frame description file (TOML/JSON); DataError "FILE: KEY: ..."
SpecFormat(FrameSpec)                   # .name "spec:NAME", .n_gyros, .seq_modulus, .gyro_names,
    # .aux_names, .frame_size, .encode(frame), .parser() (ASCII: an AsciiFormat's, .ascii; binary:
    # SpecBinaryParser, runs of back-to-back frames checked with numpy), .spec, .from_file(path)
gyro_names(fmt) -> tuple[str, ...]     # a description's gyro columns, else gyro1..gyroN
builtin_description(fmt) -> dict        # the built-in format (with its options) as a description
AsciiFormat(..., scales=((column, factor, offset), ...), tick_hz=None, time_wrap=None)  # the extra
    # options ASCII descriptions use; columns may name acc*/temp*/mag* channels (.aux_columns)
make_parser(fmt) -> Parser   # .feed(bytes) -> list[Frame] (any chunks; never raises), .pending,
                             # .stats -> ParserStats(frames, parse_errors, checksum_errors,
                             #   bytes_discarded, dropped, restarts, duplicates) frozen snapshot;
                             # .resync(): bytes were lost before the next (none spliced across)
SequenceCounter(modulus=65536, max_gap=None).update(seq) -> missing   # d=(seq-last) mod M: d==1 next,
    # 1<d<=max_gap+1 drops d-1, d==0 duplicate, else restart (max_gap default min(4096, M//2));
    # .frames .dropped .restarts .duplicates .index (unwrapped slot) .last_seq
# acquisition.frame_spec (descriptions), acquisition.checksums
load_frame_spec(path) -> FrameSpec      # TOML or JSON; parse_frame_spec(mapping, source) checks a mapping
FrameSpec(name, kind, source, fields, header, size, checksum, delimiter, star_checksum, rate_hz)
    # .gyros .aux .seq .time .role(r); FieldSpec(name, role, at, type, byte_order, factor, offset,
    # wrap, tick_hz, value) (factor: recorded units per count); ChecksumSpec(algorithm, first, last, field)
shipped_descriptions() -> list[Path]    # resources/frames/*.toml|json
CHECKSUMS[name] -> Checksum(bits, one(bytes) -> int, rows(uint8 (k, n)) -> uint64 (k,))
    # xor-8, byte-sum-8, byte-sum-16, crc-16/ccitt-false, crc-32
# acquisition.simulated_device
SimulatedDevice(fmt="ascii", rate_hz=100.0, garbage=0.0, corrupt=0.0, drop=0.0, seed=None,
                noises=None, queue_limit=65536, frames=None)   # fmt: any format or description;
    # noises default PAPER_PRESET repeated to fmt.n_gyros; a description's other channels come from
    # aux_channels.AuxChannels(names, seed).next() (a board at rest); corrupt > 0 needs a checksum
    .port (stable symlink -> current /dev/pts/N), .device, .start(), .stop(), with-statement,
    .disconnect(), .reconnect(), .connected, .finished (all `frames` written), .counters() ->
    SimCounters(frames_sent, corrupted, dropped, overflowed, offline, garbage_bytes, bytes_sent,
                reconnects, queued), .intact, .sequence_numbers (= sent+dropped+overflowed+offline+queued)
```

The pty is opened in the constructor, so a reader can open `.port` before `start()` and see every
frame. Writes never block: what the pty cannot take waits in a queue of whole frames; past
`queue_limit` bytes, frames are counted as `overflowed` (seq skipped). Junk and corrupted frames are
always detectable (binary CRC, ASCII checksum, or in plain ASCII a byte no number may contain).
"""
