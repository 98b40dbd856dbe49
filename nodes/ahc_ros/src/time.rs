//! ROS time: the wire type [`Time`] and the node [`Clock`].
//!
//! ROS time is nanoseconds since the Unix epoch. A node's clock reads the
//! system (wall) clock, or, while its `use_sim_time` parameter is true, the
//! latest `rosgraph_msgs/msg/Clock` received on `/clock` (zero until the first
//! one arrives, as in rclcpp and rclpy).

use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::Arc;
use tokio::sync::watch;

/// `builtin_interfaces/msg/Time`, the project's one time type (from `ahc_msgs`):
/// the clock returns it and message headers carry it, with no conversion.
pub use ahc_msgs::Time;

/// Conversions and arithmetic for [`Time`] beyond what `ahc_msgs` gives
/// (`from_nanos`, `to_nanos`, `as_secs_f64`). Bring it into scope with
/// `use ahc_ros::TimeExt;`.
///
/// A negative time has a negative `sec` and a positive `nanosec` (-0.25 s is
/// `sec: -1, nanosec: 750_000_000`), as in ROS; out-of-range values saturate
/// at the limits of `sec: i32` (2038), as `Time::from_nanos` does.
pub trait TimeExt: Sized {
    /// The system clock now.
    fn now_wall() -> Self;
    /// From seconds since the epoch (nearest nanosecond); saturates; NaN is zero.
    fn from_secs_f64(secs: f64) -> Self;
    fn from_system_time(t: std::time::SystemTime) -> Self;
    fn to_system_time(self) -> std::time::SystemTime;
    /// `self - earlier` in nanoseconds (negative if `earlier` is later).
    fn nanos_since(self, earlier: Self) -> i64;
    /// `self - earlier` in seconds.
    fn secs_since(self, earlier: Self) -> f64;
    /// `self + nanos`, saturating.
    fn add_nanos(self, nanos: i64) -> Self;
    /// `self + d`, saturating.
    fn add_duration(self, d: std::time::Duration) -> Self;
    /// `self - d`, saturating.
    fn sub_duration(self, d: std::time::Duration) -> Self;
    /// `seconds.nanoseconds`, as ROS log lines print time.
    fn display(self) -> String;
}

fn duration_nanos(d: std::time::Duration) -> i64 {
    i64::try_from(d.as_nanos()).unwrap_or(i64::MAX)
}

impl TimeExt for Time {
    fn now_wall() -> Time {
        Time::from_system_time(std::time::SystemTime::now())
    }

    fn from_secs_f64(secs: f64) -> Time {
        if secs.is_nan() {
            return Time::default();
        }
        let nanos = (secs * 1e9).round();
        if nanos >= i64::MAX as f64 {
            Time::from_nanos(i64::MAX)
        } else if nanos <= i64::MIN as f64 {
            Time::from_nanos(i64::MIN)
        } else {
            Time::from_nanos(nanos as i64)
        }
    }

    fn from_system_time(t: std::time::SystemTime) -> Time {
        match t.duration_since(std::time::UNIX_EPOCH) {
            Ok(d) => Time::from_nanos(duration_nanos(d)),
            Err(e) => Time::from_nanos(-duration_nanos(e.duration())),
        }
    }

    fn to_system_time(self) -> std::time::SystemTime {
        let n = self.to_nanos();
        if n >= 0 {
            std::time::UNIX_EPOCH + std::time::Duration::from_nanos(n as u64)
        } else {
            std::time::UNIX_EPOCH - std::time::Duration::from_nanos(n.unsigned_abs())
        }
    }

    fn nanos_since(self, earlier: Time) -> i64 {
        self.to_nanos() - earlier.to_nanos()
    }

    fn secs_since(self, earlier: Time) -> f64 {
        self.nanos_since(earlier) as f64 * 1e-9
    }

    fn add_nanos(self, nanos: i64) -> Time {
        Time::from_nanos(self.to_nanos().saturating_add(nanos))
    }

    fn add_duration(self, d: std::time::Duration) -> Time {
        self.add_nanos(duration_nanos(d))
    }

    fn sub_duration(self, d: std::time::Duration) -> Time {
        self.add_nanos(-duration_nanos(d))
    }

    fn display(self) -> String {
        format!("{}.{:09}", self.sec, self.nanosec)
    }
}

/// To ros2-client's wire time (`/rosout`, `/parameter_events` stamps).
pub(crate) fn to_ros2(t: Time) -> ros2_client::builtin_interfaces::Time {
    ros2_client::builtin_interfaces::Time::from_nanos(t.to_nanos())
}

/// From ros2-client's in-memory time (DDS receive and source stamps).
pub(crate) fn from_ros_time(t: ros2_client::ROSTime) -> Time {
    Time::from_nanos(t.to_nanos())
}

/// A node's ROS clock. Cheap to clone; all clones share the same state.
#[derive(Clone)]
pub struct Clock {
    inner: Arc<ClockInner>,
}

struct ClockInner {
    use_sim_time: AtomicBool,
    sim_nanos: AtomicI64,
    /// Latest simulated time, changed on every accepted `/clock` message.
    ticks: watch::Sender<Time>,
    /// Mirrors `use_sim_time`, so a task can wait for it to become true.
    mode: watch::Sender<bool>,
}

impl Clock {
    /// A clock reading wall time until [`Clock::set_use_sim_time`] turns on
    /// simulated time.
    pub fn new() -> Clock {
        Clock {
            inner: Arc::new(ClockInner {
                use_sim_time: AtomicBool::new(false),
                sim_nanos: AtomicI64::new(0),
                ticks: watch::Sender::new(Time::default()),
                mode: watch::Sender::new(false),
            }),
        }
    }

    /// ROS time now: wall time, or the latest simulated time.
    pub fn now(&self) -> Time {
        if self.is_sim() {
            self.sim_now()
        } else {
            Time::now_wall()
        }
    }

    /// Is the clock following `/clock` (`use_sim_time` true)?
    pub fn is_sim(&self) -> bool {
        self.inner.use_sim_time.load(Ordering::Acquire)
    }

    /// The latest simulated time, whatever the mode (zero before any `/clock`).
    pub fn sim_now(&self) -> Time {
        Time::from_nanos(self.inner.sim_nanos.load(Ordering::Acquire))
    }

    /// Switches between wall and simulated time. The node does this when its
    /// `use_sim_time` parameter changes; call it directly only on a clock of
    /// your own (tests, offline tools).
    pub fn set_use_sim_time(&self, on: bool) {
        self.inner.use_sim_time.store(on, Ordering::Release);
        self.inner.mode.send_replace(on);
    }

    /// Sets the simulated time, as a `/clock` message does. Time may go
    /// backwards (a simulator reset or a bag loop), as ROS allows.
    pub fn set_sim_time(&self, t: Time) {
        self.inner.sim_nanos.store(t.to_nanos(), Ordering::Release);
        self.inner.ticks.send_replace(t);
    }

    /// A receiver that changes on every simulated-time update: a node that
    /// steps once per `/clock` tick awaits `changed()` on it.
    pub fn ticks(&self) -> watch::Receiver<Time> {
        self.inner.ticks.subscribe()
    }

    /// A receiver of the `use_sim_time` mode.
    pub fn mode(&self) -> watch::Receiver<bool> {
        self.inner.mode.subscribe()
    }

    /// Waits until ROS time reaches `t`: a tokio sleep on wall time, or until
    /// a `/clock` tick reaches `t` on simulated time (a switch of mode while
    /// waiting is followed). For a fixed-rate loop on ROS time:
    /// `next = next.add_duration(period); clock.sleep_until(next).await`.
    pub async fn sleep_until(&self, t: Time) {
        loop {
            // Subscribe before checking, so no change between check and wait is lost.
            let mut mode = self.mode();
            if self.is_sim() {
                let mut ticks = self.ticks();
                if self.sim_now() >= t {
                    return;
                }
                tokio::select! {
                    r = ticks.changed() => if r.is_err() { return },
                    _ = mode.changed() => {}
                }
            } else {
                let now = Time::now_wall();
                if now >= t {
                    return;
                }
                let wait = std::time::Duration::from_nanos(t.nanos_since(now) as u64);
                tokio::select! {
                    _ = tokio::time::sleep(wait) => {}
                    _ = mode.changed() => {}
                }
            }
        }
    }
}

impl Default for Clock {
    fn default() -> Self {
        Clock::new()
    }
}

impl std::fmt::Debug for Clock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Clock")
            .field("use_sim_time", &self.is_sim())
            .field("sim_now", &self.sim_now().display())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_and_arithmetic() {
        let t = Time::from_secs_f64(12.25);
        assert_eq!(t, Time { sec: 12, nanosec: 250_000_000 });
        assert_eq!(t.as_secs_f64(), 12.25);
        let u = t.add_duration(std::time::Duration::from_millis(1_800));
        assert_eq!(u, Time { sec: 14, nanosec: 50_000_000 });
        assert_eq!(u.nanos_since(t), 1_800_000_000);
        assert_eq!(t.nanos_since(u), -1_800_000_000);
        assert!((u.secs_since(t) - 1.8).abs() < 1e-12);
        assert_eq!(u.sub_duration(std::time::Duration::from_millis(1_800)), t);
        assert!(t < u && Time { sec: -1, nanosec: 999_999_999 } < Time::default());
        assert_eq!(t.display(), "12.250000000");
        assert_eq!(Time::from_secs_f64(-0.25), Time { sec: -1, nanosec: 750_000_000 });
    }

    #[test]
    fn out_of_range_saturates() {
        let max = Time { sec: i32::MAX, nanosec: 999_999_999 };
        let min = Time { sec: i32::MIN, nanosec: 0 };
        assert_eq!(Time::from_secs_f64(1e30), max);
        assert_eq!(Time::from_secs_f64(-1e30), min);
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::default());
        assert_eq!(max.add_nanos(i64::MAX), max);
        assert_eq!(max.add_duration(std::time::Duration::MAX), max);
    }

    #[test]
    fn system_time_and_ros2_client_conversions() {
        let st = std::time::UNIX_EPOCH + std::time::Duration::new(1_700_000_000, 42);
        let t = Time::from_system_time(st);
        assert_eq!(t, Time { sec: 1_700_000_000, nanosec: 42 });
        assert_eq!(t.to_system_time(), st);
        let before = std::time::UNIX_EPOCH - std::time::Duration::from_millis(250);
        let b = Time::from_system_time(before);
        assert_eq!(b, Time { sec: -1, nanosec: 750_000_000 });
        assert_eq!(b.to_system_time(), before);
        assert_eq!(to_ros2(t).to_nanos(), t.to_nanos());
        assert_eq!(from_ros_time(ros2_client::ROSTime::from_nanos(t.to_nanos())), t);
        assert!(Time::now_wall().sec > 1_600_000_000);
    }

    #[tokio::test]
    async fn sleep_until_follows_wall_and_sim_time() {
        let c = Clock::new();
        let start = std::time::Instant::now();
        c.sleep_until(Time::now_wall().add_duration(std::time::Duration::from_millis(30))).await;
        assert!(start.elapsed() >= std::time::Duration::from_millis(29));

        c.set_use_sim_time(true);
        let waiter = {
            let c = c.clone();
            tokio::spawn(async move { c.sleep_until(Time { sec: 10, nanosec: 0 }).await })
        };
        for s in 1..=9 {
            c.set_sim_time(Time { sec: s, nanosec: 0 });
            tokio::task::yield_now().await;
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
        assert!(!waiter.is_finished(), "woke before sim time reached 10 s");
        c.set_sim_time(Time { sec: 10, nanosec: 0 });
        tokio::time::timeout(std::time::Duration::from_secs(1), waiter).await.unwrap().unwrap();

        // A wall-time target long past is reached at once when sim time is switched off.
        let waiter = {
            let c = c.clone();
            tokio::spawn(async move { c.sleep_until(Time { sec: 1_000_000, nanosec: 0 }).await })
        };
        tokio::task::yield_now().await;
        c.set_use_sim_time(false);
        tokio::time::timeout(std::time::Duration::from_secs(1), waiter).await.unwrap().unwrap();
    }

    #[test]
    fn clock_switches_between_wall_and_sim_time() {
        let c = Clock::new();
        assert!(!c.is_sim());
        assert!(c.now().sec > 1_600_000_000);
        let mut ticks = c.ticks();
        c.set_use_sim_time(true);
        assert_eq!(c.now(), Time::default(), "no /clock yet reads zero");
        c.set_sim_time(Time { sec: 5, nanosec: 0 });
        assert!(ticks.has_changed().unwrap());
        assert_eq!(*ticks.borrow_and_update(), Time { sec: 5, nanosec: 0 });
        assert_eq!(c.clone().now(), Time { sec: 5, nanosec: 0 });
        c.set_sim_time(Time { sec: 4, nanosec: 0 });
        assert_eq!(c.now(), Time { sec: 4, nanosec: 0 }, "sim time may jump back");
        c.set_use_sim_time(false);
        assert!(c.now().sec > 1_600_000_000);
        assert_eq!(c.sim_now(), Time { sec: 4, nanosec: 0 });
    }
}
