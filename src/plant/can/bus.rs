//! The [`CanBus`] seam (send a frame, receive one with a timeout) and its SocketCAN
//! implementation, [`SocketCanBus`], which also turns controller error frames (bus-off,
//! error-passive) into errors the plant reports as faults.
//!
//! The in-memory implementation for tests and virtual drives is in
//! [`super::memory_bus`]. Nothing here knows CANopen beyond the frame type.

use super::frame::CanFrame;
use std::time::{Duration, Instant};

/// Why the bus could not send or receive.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BusError {
    #[error(
        "CAN interface {iface}: {action} failed: {message}; check that the interface exists and is up (a real one: ip link set {iface} up type can bitrate 1000000; a virtual one: ip link add dev {iface} type vcan && ip link set up {iface})"
    )]
    Io {
        iface: String,
        action: &'static str,
        message: String,
    },
    #[error(
        "CAN interface {iface}: the controller is bus-off (too many transmit errors); check wiring, termination and bit rate, then restart the interface"
    )]
    BusOff { iface: String },
    #[error(
        "CAN interface {iface}: the controller is error-passive ({detail}); the bus is unreliable, check wiring, termination and bit rate"
    )]
    ErrorPassive { iface: String, detail: String },
    #[error("CAN bus {name}: every other endpoint has gone")]
    Closed { name: String },
}

/// A CAN bus endpoint: what the CANopen master and the virtual drives talk through.
pub trait CanBus: Send {
    /// Queues one frame for transmission.
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError>;
    /// The next received frame, waiting at most `timeout`; `Ok(None)` when none came.
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, BusError>;
    /// A short description (interface name) for messages.
    fn describe(&self) -> String;
}

impl<B: CanBus + ?Sized> CanBus for Box<B> {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        (**self).send(frame)
    }
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, BusError> {
        (**self).recv_timeout(timeout)
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

/// Counts of what the socket received but could not pass on as a CANopen frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SocketCounters {
    /// Extended-id, remote or otherwise unusable frames, dropped.
    pub unusable_frames: u64,
    /// Error frames that were not fatal (warnings, protocol errors, lost arbitration).
    pub error_frames: u64,
}

/// A real SocketCAN interface (`can0`, `vcan0`) through `socketcan::CanSocket`.
pub struct SocketCanBus {
    iface: String,
    socket: socketcan::CanSocket,
    counters: SocketCounters,
}

impl SocketCanBus {
    /// Opens `iface` and enables error frames so bus-off and error-passive are seen.
    pub fn open(iface: &str) -> Result<Self, BusError> {
        use socketcan::{Socket, SocketOptions};
        let io = |action: &'static str| {
            let iface = iface.to_string();
            move |e: std::io::Error| BusError::Io {
                iface,
                action,
                message: e.to_string(),
            }
        };
        let socket = socketcan::CanSocket::open(iface).map_err(io("open"))?;
        socket
            .set_error_filter_accept_all()
            .map_err(io("enable error frames"))?;
        Ok(Self {
            iface: iface.to_string(),
            socket,
            counters: SocketCounters::default(),
        })
    }

    pub fn counters(&self) -> SocketCounters {
        self.counters
    }

    fn io_error(&self, action: &'static str, e: std::io::Error) -> BusError {
        BusError::Io {
            iface: self.iface.clone(),
            action,
            message: e.to_string(),
        }
    }

    /// Waits until a frame can be read or `timeout` passes, with nanosecond resolution:
    /// `ppoll`, because `poll`'s millisecond timeout (what `read_frame_timeout` uses)
    /// truncates a 0.8 ms TPDO deadline to 0, and `SO_RCVTIMEO` rounds to jiffies.
    fn wait_readable(&self, timeout: Duration) -> std::io::Result<bool> {
        use std::os::fd::AsRawFd;
        let mut pfd = libc::pollfd {
            fd: self.socket.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let ts = libc::timespec {
            tv_sec: libc::time_t::try_from(timeout.as_secs()).unwrap_or(libc::time_t::MAX),
            tv_nsec: libc::c_long::from(timeout.subsec_nanos() as i32),
        };
        // SAFETY: `pfd` and `ts` live across the call, nfds = 1 matches the one pollfd,
        // and a null signal mask leaves the mask unchanged.
        let r = unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
        if r < 0 {
            Err(std::io::Error::last_os_error())
        } else {
            Ok(r > 0)
        }
    }

    /// Maps an error frame: bus-off and error-passive are errors; the rest are counted.
    fn error_frame(&mut self, frame: socketcan::CanErrorFrame) -> Result<(), BusError> {
        error_frame_to_result(&self.iface, frame)?;
        self.counters.error_frames += 1;
        Ok(())
    }
}

/// Bus-off and error-passive (RX or TX) are errors; other error frames are not.
pub fn error_frame_to_result(iface: &str, frame: socketcan::CanErrorFrame) -> Result<(), BusError> {
    use socketcan::ErrorCause;
    use socketcan::errors::ControllerProblems;
    let error = frame.into_error();
    for cause in error.causes() {
        match cause {
            ErrorCause::BusOff => {
                return Err(BusError::BusOff {
                    iface: iface.to_string(),
                });
            }
            ErrorCause::Controller(p)
                if p.intersects(
                    ControllerProblems::RX_PASSIVE | ControllerProblems::TX_PASSIVE,
                ) =>
            {
                return Err(BusError::ErrorPassive {
                    iface: iface.to_string(),
                    detail: cause.to_string(),
                });
            }
            _ => {}
        }
    }
    Ok(())
}

impl CanBus for SocketCanBus {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        use socketcan::{EmbeddedFrame, Socket, StandardId};
        let id = StandardId::new(frame.id).ok_or_else(|| BusError::Io {
            iface: self.iface.clone(),
            action: "send",
            message: format!("id {:#05X} is not an 11-bit id", frame.id),
        })?;
        let out = socketcan::CanFrame::new(id, frame.payload()).ok_or_else(|| BusError::Io {
            iface: self.iface.clone(),
            action: "send",
            message: format!("payload of {} bytes", frame.payload().len()),
        })?;
        self.socket
            .write_frame(&out)
            .map_err(|e| self.io_error("send", e))
    }

    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, BusError> {
        use socketcan::{EmbeddedFrame, Id, Socket};
        let deadline = Instant::now() + timeout;
        loop {
            let remaining = deadline.saturating_duration_since(Instant::now());
            match self.wait_readable(remaining) {
                Ok(true) => {}
                Ok(false) => return Ok(None),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.io_error("wait for a frame", e)),
            }
            let got = match self.socket.read_frame() {
                Ok(f) => f,
                Err(e)
                    if e.kind() == std::io::ErrorKind::WouldBlock
                        || e.kind() == std::io::ErrorKind::Interrupted =>
                {
                    continue;
                }
                Err(e) => return Err(self.io_error("receive", e)),
            };
            match got {
                socketcan::CanFrame::Data(d) => match d.id() {
                    Id::Standard(id) => {
                        if let Ok(f) = CanFrame::new(id.as_raw(), d.data()) {
                            return Ok(Some(f));
                        }
                        self.counters.unusable_frames += 1;
                    }
                    Id::Extended(_) => self.counters.unusable_frames += 1,
                },
                socketcan::CanFrame::Remote(_) => self.counters.unusable_frames += 1,
                socketcan::CanFrame::Error(e) => self.error_frame(e)?,
            }
            if Instant::now() >= deadline {
                return Ok(None);
            }
        }
    }

    fn describe(&self) -> String {
        format!("SocketCAN {}", self.iface)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socketcan::CanErrorFrame;

    // Error-frame class bits and controller bytes from linux/can/error.h.
    const CAN_ERR_CRTL: u32 = 0x0000_0004;
    const CAN_ERR_BUSOFF: u32 = 0x0000_0040;
    const CAN_ERR_LOSTARB: u32 = 0x0000_0002;
    const CAN_ERR_CRTL_RX_WARNING: u8 = 0x04;
    const CAN_ERR_CRTL_TX_PASSIVE: u8 = 0x20;

    #[test]
    fn bus_off_and_error_passive_are_errors_other_error_frames_are_not() {
        let bus_off = CanErrorFrame::new_error(CAN_ERR_BUSOFF, &[]).unwrap();
        let e = error_frame_to_result("can0", bus_off).unwrap_err();
        assert_eq!(
            e,
            BusError::BusOff {
                iface: "can0".into()
            }
        );
        assert!(e.to_string().contains("bus-off"), "{e}");

        let passive =
            CanErrorFrame::new_error(CAN_ERR_CRTL, &[0, CAN_ERR_CRTL_TX_PASSIVE]).unwrap();
        let e = error_frame_to_result("can0", passive).unwrap_err();
        assert!(matches!(e, BusError::ErrorPassive { .. }), "{e}");
        assert!(e.to_string().contains("error-passive"), "{e}");

        let warning =
            CanErrorFrame::new_error(CAN_ERR_CRTL, &[0, CAN_ERR_CRTL_RX_WARNING]).unwrap();
        assert_eq!(error_frame_to_result("can0", warning), Ok(()));
        let lost = CanErrorFrame::new_error(CAN_ERR_LOSTARB, &[3]).unwrap();
        assert_eq!(error_frame_to_result("can0", lost), Ok(()));
    }
}
