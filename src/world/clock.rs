//! Clock alignment between a sender's sample times (vision `t_capture`, tracker `timestamp`,
//! the game controller's `packet_timestamp`) and the recorder's receive clock. Each sender
//! gets its own [`ClockSync`] (one per tracker uuid); vision observes `t_sent` (so that the
//! offset holds transport latency only, not the vision processing time) and maps `t_capture`.
//!
//! When the first sample arrives within [`MAX_SYNCED_DELAY_S`] of its capture time, the clocks
//! are taken as synchronised and the offset is 0 (the delay is transport latency, which frames
//! must not include: a frame at receive time T shows the world at T). Otherwise the clocks
//! differ and the offset is the running minimum of receive − capture, which includes the
//! smallest latency seen (a few ms).

/// The largest receive − capture difference (s) still taken as latency on synchronised
/// clocks. Vision latency is a few ms (fixtures README: 2–35 ms); anything beyond 0.2 s is a
/// clock offset.
pub const MAX_SYNCED_DELAY_S: f64 = 0.2;

/// Offset from one sender's clock to the receive clock.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClockSync {
    /// `None` until the first sample; then `Some(None)` when synchronised, or the running
    /// minimum of receive − capture.
    state: Option<Option<f64>>,
}

impl ClockSync {
    /// Records one sample (both times in seconds on a common epoch) and returns the capture
    /// time on the receive clock.
    pub fn to_receive_clock(&mut self, receive_s: f64, capture_s: f64) -> f64 {
        self.observe(receive_s, capture_s);
        capture_s + self.offset_s()
    }

    /// Records one packet sent at `sent_s` (sender clock) and received at `receive_s`.
    pub fn observe(&mut self, receive_s: f64, sent_s: f64) {
        let delay = receive_s - sent_s;
        let state = self.state.get_or_insert_with(|| {
            if (0.0..=MAX_SYNCED_DELAY_S).contains(&delay) {
                None
            } else {
                Some(delay)
            }
        });
        if let Some(offset) = state {
            *offset = offset.min(delay);
        }
    }

    /// The current offset (s) added to capture times.
    pub fn offset_s(&self) -> f64 {
        self.state.flatten().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synchronised_clocks_keep_capture_time() {
        let mut clock = ClockSync::default();
        assert_eq!(clock.to_receive_clock(10.004, 10.0), 10.0);
        assert_eq!(clock.to_receive_clock(10.030, 10.016), 10.016);
    }

    #[test]
    fn a_sender_18_s_ahead() {
        let mut clock = ClockSync::default();
        for i in 0..60 {
            let t = 1000.0 + f64::from(i) / 60.0;
            // Latency 2–5 ms.
            let latency = 0.002 + 0.003 * f64::from(i % 7) / 6.0;
            clock.observe(t + latency, t + 18.0);
        }
        assert!((clock.offset_s() + 17.998).abs() < 1e-9);
    }

    #[test]
    fn offset_clocks_take_the_minimum_delay() {
        let mut clock = ClockSync::default();
        clock.to_receive_clock(1000.010, 10.0);
        clock.to_receive_clock(1000.022, 10.016);
        assert!((clock.offset_s() - 990.006).abs() < 1e-9);
    }
}
