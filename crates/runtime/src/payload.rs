//! The wire formats: the robot state (versioned, little-endian, specified in
//! `docs/distributed.md` so that a robot or monitor in another language can join), the
//! observer-only telemetry, and the start signal.
//!
//! State payload, version 1 (all fields little-endian):
//!
//! | offset | size | field |
//! |---:|---:|---|
//! | 0 | 1 | version = 1 |
//! | 1 | 1 | flags: bit 0 set when `â_i` follows (learned density); other bits 0 |
//! | 2 | 2 | m, the number of `â_i` entries (`u16`; 0 without `â_i`) |
//! | 4 | 4 | robot index i (`u32`) |
//! | 8 | 8 | round k (`u64`): the state after k steps |
//! | 16 | 8 | simulated time t (`f64`) |
//! | 24 | 8 | x of `p_i` (`f64`) |
//! | 32 | 8 | y of `p_i` (`f64`) |
//! | 40 | 8 m | `â_i(1..m)` (`f64` each) |
//!
//! 40 bytes for a known density, 40 + 8 m with `â_i` (120 for the paper's m = 10).

use crate::RuntimeError;
use ladybug_geometry::Point;

/// The state payload's version byte.
pub const STATE_VERSION: u8 = 1;
/// Bytes of a state payload before `â_i`.
pub const STATE_HEADER: usize = 40;
/// The telemetry payload's version byte.
pub const TELEMETRY_VERSION: u8 = 1;
/// The start signal's version byte.
pub const START_VERSION: u8 = 1;

fn bad(what: &'static str, reason: impl Into<String>) -> RuntimeError {
    RuntimeError::Payload {
        what,
        reason: reason.into(),
    }
}

/// What robot i tells the others after each step (eq. 6's state, plus `â_i` for the
/// consensus term of the adaptive law).
#[derive(Debug, Clone, PartialEq)]
pub struct StateMsg {
    /// Robot index i.
    pub robot: usize,
    /// Round k (the state after k steps of dt).
    pub round: u64,
    /// Simulated time t.
    pub time: f64,
    /// `p_i(t)`.
    pub position: Point,
    /// `â_i(t)` (empty for a known density).
    pub a_hat: Vec<f64>,
}

impl StateMsg {
    /// Encode as the version-1 layout.
    pub fn encode(&self) -> Vec<u8> {
        let m = self.a_hat.len();
        let mut w = Vec::with_capacity(STATE_HEADER + 8 * m);
        w.push(STATE_VERSION);
        w.push(u8::from(m > 0));
        w.extend_from_slice(&(m as u16).to_le_bytes());
        w.extend_from_slice(&(self.robot as u32).to_le_bytes());
        w.extend_from_slice(&self.round.to_le_bytes());
        for v in [self.time, self.position.x, self.position.y] {
            w.extend_from_slice(&v.to_le_bytes());
        }
        for a in &self.a_hat {
            w.extend_from_slice(&a.to_le_bytes());
        }
        w
    }

    /// Decode a version-1 payload, checking its length and that every number is finite.
    ///
    /// # Errors
    /// [`RuntimeError::Payload`] naming what is wrong.
    pub fn decode(bytes: &[u8]) -> Result<Self, RuntimeError> {
        let mut r = Reader::new("state", bytes);
        let version = r.u8()?;
        if version != STATE_VERSION {
            return Err(bad(
                "state",
                format!("version {version}, this build reads version {STATE_VERSION}"),
            ));
        }
        let flags = r.u8()?;
        let m = r.u16()? as usize;
        if flags & !1 != 0 || (flags & 1 == 1) != (m > 0) {
            return Err(bad("state", format!("flags {flags:#04x} with m = {m}")));
        }
        if bytes.len() != STATE_HEADER + 8 * m {
            return Err(bad(
                "state",
                format!("{} bytes, expected {}", bytes.len(), STATE_HEADER + 8 * m),
            ));
        }
        let robot = r.u32()? as usize;
        let round = r.u64()?;
        let time = r.f64()?;
        let position = Point::new(r.f64()?, r.f64()?);
        let a_hat = (0..m).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            robot,
            round,
            time,
            position,
            a_hat,
        })
    }
}

/// A survivor's notice that robot `robot` is gone (its liveliness token was deleted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Notice {
    /// The robot that died or froze.
    pub robot: usize,
    /// Wall clock (ns since the Unix epoch) when the survivor noticed.
    pub wall_ns: u64,
    /// The survivor's round then.
    pub round: u64,
}

/// Cumulative counters of one robot.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// State messages published (first sends and answers to re-queries).
    pub states_sent: u64,
    /// Bytes of those.
    pub state_bytes_sent: u64,
    /// State messages that reached the shim (subscription and re-query replies).
    pub states_received: u64,
    /// Bytes of those.
    pub state_bytes_received: u64,
    /// State messages the shim dropped (the injected loss).
    pub states_dropped: u64,
    /// Re-queries sent for missing states.
    pub queries_sent: u64,
    /// Re-queries answered.
    pub replies_sent: u64,
    /// Telemetry messages published (to the observer only).
    pub telemetry_sent: u64,
    /// Bytes of those.
    pub telemetry_bytes_sent: u64,
    /// CPU time of the controller (cell, law, update), ns.
    pub controller_cpu_ns: u64,
    /// CPU time of the whole process (controller, transport, bookkeeping), ns.
    pub process_cpu_ns: u64,
}

/// What a robot reports to the observer for round k (robots never read it).
#[derive(Debug, Clone, PartialEq)]
pub struct TelemetryMsg {
    /// Robot index i.
    pub robot: usize,
    /// Round k.
    pub round: u64,
    /// Simulated time.
    pub time: f64,
    /// `p_i` at round k.
    pub position: Point,
    /// Whether the cell of round k was certified (otherwise the robot held still).
    pub certified: bool,
    /// The area of the cell the robot computed itself (0 when not certified).
    pub own_cell_area: f64,
    /// `‖e_i‖` (known density) or `‖ê_i‖` (learned) from the robot's own cell.
    pub error_norm: f64,
    /// Wall clock at publication (ns since the Unix epoch).
    pub wall_ns: u64,
    /// Counters so far.
    pub counters: Counters,
    /// Deaths and freezes noticed since the last telemetry.
    pub notices: Vec<Notice>,
    /// `â_i` and `Λ_i` (packed upper triangle), on recorded rounds of adaptive runs.
    pub learner: Option<(Vec<f64>, Vec<f64>)>,
}

impl TelemetryMsg {
    /// Encode (little-endian, version byte first).
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(256);
        w.push(TELEMETRY_VERSION);
        w.push(u8::from(self.certified) | (u8::from(self.learner.is_some()) << 1));
        let m = self.learner.as_ref().map_or(0, |l| l.0.len());
        w.extend_from_slice(&(m as u16).to_le_bytes());
        w.extend_from_slice(&(self.robot as u32).to_le_bytes());
        w.extend_from_slice(&self.round.to_le_bytes());
        for v in [
            self.time,
            self.position.x,
            self.position.y,
            self.own_cell_area,
            self.error_norm,
        ] {
            w.extend_from_slice(&v.to_le_bytes());
        }
        let c = &self.counters;
        for v in [
            self.wall_ns,
            c.states_sent,
            c.state_bytes_sent,
            c.states_received,
            c.state_bytes_received,
            c.states_dropped,
            c.queries_sent,
            c.replies_sent,
            c.telemetry_sent,
            c.telemetry_bytes_sent,
            c.controller_cpu_ns,
            c.process_cpu_ns,
        ] {
            w.extend_from_slice(&v.to_le_bytes());
        }
        w.extend_from_slice(&(self.notices.len() as u32).to_le_bytes());
        for n in &self.notices {
            w.extend_from_slice(&(n.robot as u32).to_le_bytes());
            w.extend_from_slice(&n.wall_ns.to_le_bytes());
            w.extend_from_slice(&n.round.to_le_bytes());
        }
        if let Some((a, lambda)) = &self.learner {
            for v in a.iter().chain(lambda) {
                w.extend_from_slice(&v.to_le_bytes());
            }
        }
        w
    }

    /// Decode.
    ///
    /// # Errors
    /// [`RuntimeError::Payload`].
    pub fn decode(bytes: &[u8]) -> Result<Self, RuntimeError> {
        let mut r = Reader::new("telemetry", bytes);
        let version = r.u8()?;
        if version != TELEMETRY_VERSION {
            return Err(bad("telemetry", format!("version {version}")));
        }
        let flags = r.u8()?;
        let m = r.u16()? as usize;
        let robot = r.u32()? as usize;
        let round = r.u64()?;
        let time = r.f64()?;
        let position = Point::new(r.f64()?, r.f64()?);
        let own_cell_area = r.f64()?;
        let error_norm = r.f64()?;
        let wall_ns = r.u64()?;
        let counters = Counters {
            states_sent: r.u64()?,
            state_bytes_sent: r.u64()?,
            states_received: r.u64()?,
            state_bytes_received: r.u64()?,
            states_dropped: r.u64()?,
            queries_sent: r.u64()?,
            replies_sent: r.u64()?,
            telemetry_sent: r.u64()?,
            telemetry_bytes_sent: r.u64()?,
            controller_cpu_ns: r.u64()?,
            process_cpu_ns: r.u64()?,
        };
        let count = r.u32()? as usize;
        if count > bytes.len() / 20 {
            return Err(bad("telemetry", format!("{count} notices")));
        }
        let mut notices = Vec::with_capacity(count);
        for _ in 0..count {
            notices.push(Notice {
                robot: r.u32()? as usize,
                wall_ns: r.u64()?,
                round: r.u64()?,
            });
        }
        let learner = if flags & 2 != 0 {
            let a = (0..m).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
            let l = (0..m * (m + 1) / 2)
                .map(|_| r.f64())
                .collect::<Result<Vec<_>, _>>()?;
            Some((a, l))
        } else {
            None
        };
        r.finish()?;
        Ok(Self {
            robot,
            round,
            time,
            position,
            certified: flags & 1 != 0,
            own_cell_area,
            error_norm,
            wall_ns,
            counters,
            notices,
            learner,
        })
    }
}

/// The observer's start signal: the only thing it ever sends the robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StartMsg {
    /// Wall clock (ns since the Unix epoch) of tick 0 (asynchronous mode's clock; lock-step
    /// robots start at once).
    pub epoch_ns: u64,
}

impl StartMsg {
    /// Encode: version byte, 7 zero bytes, the epoch (`u64`).
    pub fn encode(&self) -> Vec<u8> {
        let mut w = vec![START_VERSION, 0, 0, 0, 0, 0, 0, 0];
        w.extend_from_slice(&self.epoch_ns.to_le_bytes());
        w
    }

    /// Decode.
    ///
    /// # Errors
    /// [`RuntimeError::Payload`].
    pub fn decode(bytes: &[u8]) -> Result<Self, RuntimeError> {
        let mut r = Reader::new("start", bytes);
        if r.u8()? != START_VERSION || bytes.len() != 16 {
            return Err(bad("start", "unknown version or length"));
        }
        for _ in 0..7 {
            r.u8()?;
        }
        Ok(Self { epoch_ns: r.u64()? })
    }
}

struct Reader<'a> {
    what: &'static str,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn new(what: &'static str, bytes: &'a [u8]) -> Self {
        Self { what, bytes, at: 0 }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], RuntimeError> {
        let end = self.at + N;
        let slice = self.bytes.get(self.at..end).ok_or_else(|| {
            bad(
                self.what,
                format!("truncated at byte {} of {}", self.at, self.bytes.len()),
            )
        })?;
        self.at = end;
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        Ok(out)
    }

    fn u8(&mut self) -> Result<u8, RuntimeError> {
        Ok(self.take::<1>()?[0])
    }

    fn u16(&mut self) -> Result<u16, RuntimeError> {
        Ok(u16::from_le_bytes(self.take()?))
    }

    fn u32(&mut self) -> Result<u32, RuntimeError> {
        Ok(u32::from_le_bytes(self.take()?))
    }

    fn u64(&mut self) -> Result<u64, RuntimeError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    fn f64(&mut self) -> Result<f64, RuntimeError> {
        let at = self.at;
        let v = f64::from_le_bytes(self.take()?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(self.what, format!("non-finite number at byte {at}")))
        }
    }

    fn finish(&self) -> Result<(), RuntimeError> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(bad(
                self.what,
                format!("{} trailing bytes", self.bytes.len() - self.at),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout of docs/distributed.md, byte by byte, written out independently of
    /// `encode` (a monitor in another language would do exactly this).
    #[test]
    fn state_layout_is_the_documented_one() {
        let msg = StateMsg {
            robot: 3,
            round: 258,
            time: 2.58,
            position: Point::new(0.25, -0.5),
            a_hat: vec![0.1, 100.0],
        };
        let mut expected = vec![1u8, 1, 2, 0, 3, 0, 0, 0, 2, 1, 0, 0, 0, 0, 0, 0];
        for v in [2.58f64, 0.25, -0.5, 0.1, 100.0] {
            expected.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        assert_eq!(msg.encode(), expected);
        assert_eq!(StateMsg::decode(&expected).unwrap(), msg);
        let known = StateMsg {
            a_hat: vec![],
            ..msg
        };
        let bytes = known.encode();
        assert_eq!(bytes.len(), STATE_HEADER);
        assert_eq!(&bytes[..4], &[1, 0, 0, 0]);
        assert_eq!(StateMsg::decode(&bytes).unwrap(), known);
    }

    #[test]
    fn bad_states_are_named() {
        let msg = StateMsg {
            robot: 0,
            round: 1,
            time: 0.01,
            position: Point::new(0.5, 0.5),
            a_hat: vec![],
        };
        let good = msg.encode();
        let mut v2 = good.clone();
        v2[0] = 2;
        assert!(
            StateMsg::decode(&v2)
                .unwrap_err()
                .to_string()
                .contains("version 2")
        );
        assert!(StateMsg::decode(&good[..39]).is_err());
        let mut nan = good.clone();
        nan[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(
            StateMsg::decode(&nan)
                .unwrap_err()
                .to_string()
                .contains("non-finite")
        );
        let mut flagged = good;
        flagged[1] = 1;
        assert!(StateMsg::decode(&flagged).is_err());
    }

    #[test]
    fn telemetry_and_start_round_trip() {
        let t = TelemetryMsg {
            robot: 7,
            round: 12,
            time: 0.12,
            position: Point::new(0.3, 0.4),
            certified: true,
            own_cell_area: 0.125,
            error_norm: 0.01,
            wall_ns: 1_700_000_000_000_000_000,
            counters: Counters {
                states_sent: 13,
                state_bytes_sent: 520,
                states_received: 90,
                state_bytes_received: 3600,
                states_dropped: 3,
                queries_sent: 4,
                replies_sent: 5,
                telemetry_sent: 12,
                telemetry_bytes_sent: 2000,
                controller_cpu_ns: 1234,
                process_cpu_ns: 99999,
            },
            notices: vec![Notice {
                robot: 2,
                wall_ns: 5,
                round: 11,
            }],
            learner: Some((vec![0.1, 0.2], vec![1.0, 2.0, 3.0])),
        };
        assert_eq!(TelemetryMsg::decode(&t.encode()).unwrap(), t);
        let s = StartMsg { epoch_ns: 42 };
        assert_eq!(StartMsg::decode(&s.encode()).unwrap(), s);
    }
}
