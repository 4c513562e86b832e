//! An in-memory CAN bus for tests and virtual drives: any number of queued endpoints
//! ([`MemoryEndpoint`], each a [`CanBus`]) and synchronous [`Responder`]s.
//!
//! Every frame sent by one participant is delivered to all the others, as on a real
//! bus. Endpoint queues are bounded; a frame that finds a queue full is dropped there and
//! counted ([`MemoryBus::overflows`]). Responders (the virtual drives) are called inside
//! `send`, so a test that drives the master and the drives through one bus is single
//! threaded and deterministic: a SYNC comes back with its TPDOs before `send` returns.
//! An endpoint alone with responders returns from `recv_timeout` at once when its queue
//! is empty, because nothing can arrive while it waits; tests therefore never sleep.

use super::bus::{BusError, CanBus};
use super::frame::CanFrame;
use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// A synchronous participant: answers each frame it sees by pushing frames to `out`.
pub trait Responder: Send {
    fn on_frame(&mut self, frame: &CanFrame, out: &mut Vec<CanFrame>);
}

impl<R: Responder> Responder for Arc<Mutex<R>> {
    fn on_frame(&mut self, frame: &CanFrame, out: &mut Vec<CanFrame>) {
        self.lock()
            .unwrap_or_else(PoisonError::into_inner)
            .on_frame(frame, out);
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Endpoint(usize),
    Responder(usize),
}

struct Queue {
    name: String,
    open: bool,
    frames: VecDeque<CanFrame>,
    overflows: u64,
}

struct Hub {
    capacity: usize,
    queues: Vec<Queue>,
    responders: Vec<Box<dyn Responder>>,
    frames_sent: u64,
}

impl Hub {
    fn open_endpoints(&self) -> usize {
        self.queues.iter().filter(|q| q.open).count()
    }

    fn deliver(&mut self, from: Source, frame: CanFrame) {
        let mut work = VecDeque::from([(from, frame)]);
        let mut out = Vec::new();
        while let Some((src, f)) = work.pop_front() {
            self.frames_sent += 1;
            let capacity = self.capacity;
            for (i, q) in self.queues.iter_mut().enumerate() {
                if src == Source::Endpoint(i) || !q.open {
                    continue;
                }
                if q.frames.len() >= capacity {
                    q.overflows += 1;
                } else {
                    q.frames.push_back(f);
                }
            }
            for (j, r) in self.responders.iter_mut().enumerate() {
                if src == Source::Responder(j) {
                    continue;
                }
                out.clear();
                r.on_frame(&f, &mut out);
                work.extend(out.drain(..).map(|o| (Source::Responder(j), o)));
            }
        }
    }
}

struct Shared {
    hub: Mutex<Hub>,
    arrived: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Hub> {
        self.hub.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The bus itself; cheap to clone (all clones are the same bus).
#[derive(Clone)]
pub struct MemoryBus {
    shared: Arc<Shared>,
}

impl MemoryBus {
    /// A bus whose endpoint queues hold at most `queue_capacity` frames each.
    pub fn new(queue_capacity: usize) -> Self {
        Self {
            shared: Arc::new(Shared {
                hub: Mutex::new(Hub {
                    capacity: queue_capacity.max(1),
                    queues: Vec::new(),
                    responders: Vec::new(),
                    frames_sent: 0,
                }),
                arrived: Condvar::new(),
            }),
        }
    }

    /// A new queued endpoint named `name` (it sees frames sent after it was made).
    pub fn endpoint(&self, name: &str) -> MemoryEndpoint {
        let mut hub = self.shared.lock();
        hub.queues.push(Queue {
            name: name.to_string(),
            open: true,
            frames: VecDeque::new(),
            overflows: 0,
        });
        MemoryEndpoint {
            shared: Arc::clone(&self.shared),
            index: hub.queues.len() - 1,
            name: name.to_string(),
        }
    }

    /// Attaches a synchronous responder; it sees every frame the others send.
    pub fn attach(&self, responder: impl Responder + 'static) {
        self.shared.lock().responders.push(Box::new(responder));
    }

    /// Frames dropped because an endpoint's queue was full, per endpoint name.
    pub fn overflows(&self) -> Vec<(String, u64)> {
        let hub = self.shared.lock();
        hub.queues
            .iter()
            .map(|q| (q.name.clone(), q.overflows))
            .collect()
    }

    /// The names of the endpoints still open (not dropped): a dropped endpoint can send
    /// nothing more, so a test can see that a master is gone instead of waiting for
    /// silence.
    pub fn open_endpoints(&self) -> Vec<String> {
        let hub = self.shared.lock();
        hub.queues
            .iter()
            .filter(|q| q.open)
            .map(|q| q.name.clone())
            .collect()
    }

    /// Every frame put on the bus so far, by anyone.
    pub fn frames_sent(&self) -> u64 {
        self.shared.lock().frames_sent
    }
}

/// One queued participant of a [`MemoryBus`].
pub struct MemoryEndpoint {
    shared: Arc<Shared>,
    index: usize,
    name: String,
}

impl MemoryEndpoint {
    /// Frames this endpoint lost to a full queue.
    pub fn overflows(&self) -> u64 {
        self.shared
            .lock()
            .queues
            .get(self.index)
            .map_or(0, |q| q.overflows)
    }
}

impl Drop for MemoryEndpoint {
    fn drop(&mut self) {
        let mut hub = self.shared.lock();
        if let Some(q) = hub.queues.get_mut(self.index) {
            q.open = false;
            q.frames.clear();
        }
        drop(hub);
        self.shared.arrived.notify_all();
    }
}

impl CanBus for MemoryEndpoint {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        self.shared
            .lock()
            .deliver(Source::Endpoint(self.index), *frame);
        self.shared.arrived.notify_all();
        Ok(())
    }

    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, BusError> {
        let deadline = Instant::now() + timeout;
        let mut hub = self.shared.lock();
        loop {
            if let Some(f) = hub
                .queues
                .get_mut(self.index)
                .and_then(|q| q.frames.pop_front())
            {
                return Ok(Some(f));
            }
            // Alone with synchronous responders: nothing can arrive while waiting.
            if hub.open_endpoints() <= 1 {
                return Ok(None);
            }
            let remaining = deadline.saturating_duration_since(Instant::now());
            if remaining.is_zero() {
                return Ok(None);
            }
            hub = self
                .shared
                .arrived
                .wait_timeout(hub, remaining)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }

    fn describe(&self) -> String {
        format!("in-memory bus endpoint {}", self.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, b: &[u8]) -> CanFrame {
        CanFrame::new(id, b).unwrap()
    }

    struct Echo;
    impl Responder for Echo {
        fn on_frame(&mut self, frame: &CanFrame, out: &mut Vec<CanFrame>) {
            if frame.id == 0x080 {
                out.push(f(0x181, &[1, 2]));
            }
        }
    }

    #[test]
    fn every_frame_reaches_every_other_endpoint_but_not_its_sender() {
        let bus = MemoryBus::new(8);
        let (mut a, mut b, mut c) = (bus.endpoint("a"), bus.endpoint("b"), bus.endpoint("c"));
        a.send(&f(0x100, &[7])).unwrap();
        let zero = Duration::ZERO;
        assert_eq!(b.recv_timeout(zero).unwrap(), Some(f(0x100, &[7])));
        assert_eq!(c.recv_timeout(zero).unwrap(), Some(f(0x100, &[7])));
        assert_eq!(a.recv_timeout(zero).unwrap(), None);
        assert_eq!(b.recv_timeout(zero).unwrap(), None);
    }

    #[test]
    fn full_queues_drop_and_count() {
        let bus = MemoryBus::new(2);
        let (mut a, mut b) = (bus.endpoint("a"), bus.endpoint("b"));
        for i in 0..5u8 {
            a.send(&f(0x100, &[i])).unwrap();
        }
        assert_eq!(b.overflows(), 3);
        assert_eq!(bus.overflows(), vec![("a".into(), 0), ("b".into(), 3)]);
        assert_eq!(
            b.recv_timeout(Duration::ZERO).unwrap(),
            Some(f(0x100, &[0]))
        );
        assert_eq!(
            b.recv_timeout(Duration::ZERO).unwrap(),
            Some(f(0x100, &[1]))
        );
        assert_eq!(b.recv_timeout(Duration::ZERO).unwrap(), None);
    }

    #[test]
    fn responders_answer_synchronously_and_alone_an_endpoint_never_waits() {
        let bus = MemoryBus::new(8);
        bus.attach(Echo);
        let mut a = bus.endpoint("master");
        a.send(&f(0x080, &[])).unwrap();
        assert_eq!(
            a.recv_timeout(Duration::ZERO).unwrap(),
            Some(f(0x181, &[1, 2]))
        );
        let start = Instant::now();
        assert_eq!(a.recv_timeout(Duration::from_secs(5)).unwrap(), None);
        assert!(start.elapsed() < Duration::from_secs(1));
        assert_eq!(bus.frames_sent(), 2);
    }

    #[test]
    fn an_endpoint_on_another_thread_wakes_the_receiver() {
        let bus = MemoryBus::new(8);
        let mut rx = bus.endpoint("rx");
        let mut tx = bus.endpoint("tx");
        let handle = std::thread::Builder::new()
            .name("memory-bus-test-tx".into())
            .spawn(move || tx.send(&f(0x123, &[9])).unwrap())
            .unwrap();
        let got = rx.recv_timeout(Duration::from_secs(10)).unwrap();
        handle.join().unwrap();
        assert_eq!(got, Some(f(0x123, &[9])));
    }
}
