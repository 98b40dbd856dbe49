//! A record as a schedule: when (s from its start) each decoded sample
//! arrives, with the bad frames and sample-less frames before it. A raw
//! stream without time stamps (TSS1, PSXN) gets one sample every 1/rate
//! s; `#KMB` frames keep their own spacing (when it is 0..1 s, else 1/rate);
//! a CSV record its `t` column.

use ahc_core::heave::mru::tss1::Tss1Accel;
use ahc_core::heave::mru::{csv, Decoded, Decoder, FrameError, MruFormat};

/// What arrives at `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub t: f64,
    pub events: Vec<Decoded>,
}

pub fn raw(bytes: &[u8], format: MruFormat, tss1_accel: Tss1Accel, rate: f64) -> Vec<Item> {
    let mut d = Decoder::new(format, tss1_accel);
    let mut all = d.push(bytes);
    all.extend(d.end_of_datagram());
    let step = 1.0 / rate;
    let mut items = Vec::new();
    let mut pending = Vec::new();
    let (mut t, mut last_device): (Option<f64>, Option<f64>) = (None, None);
    for e in all {
        let Decoded::Sample(s) = &e else {
            pending.push(e);
            continue;
        };
        let dt = match (last_device, s.device_time) {
            (Some(a), Some(b)) if b - a > 0.0 && b - a <= 1.0 => b - a,
            _ => step,
        };
        last_device = s.device_time.or(last_device);
        let now = t.map_or(0.0, |t| t + dt);
        t = Some(now);
        pending.push(e);
        items.push(Item { t: now, events: std::mem::take(&mut pending) });
    }
    if !pending.is_empty() {
        items.push(Item { t: t.map_or(0.0, |t| t + step), events: pending });
    }
    items
}

pub fn csv(text: &str) -> Vec<Item> {
    let mut items: Vec<Item> = Vec::new();
    let mut pending = Vec::new();
    let mut last_t: Option<f64> = None;
    for (i, line) in text.lines().enumerate() {
        match csv::parse_line(line) {
            Ok(None) => {}
            Err(e) => pending.push(Decoded::Error(FrameError { detail: format!("line {}: {}", i + 1, e.detail), ..e })),
            Ok(Some(row)) => {
                if !row.t.is_finite() || last_t.is_some_and(|l| row.t <= l) {
                    pending.push(Decoded::Error(FrameError::malformed(format!(
                        "line {}: CSV time {} does not increase",
                        i + 1,
                        row.t
                    ))));
                    continue;
                }
                last_t = Some(row.t);
                pending.push(Decoded::Sample(row.sample));
                items.push(Item { t: row.t, events: std::mem::take(&mut pending) });
            }
        }
    }
    if !pending.is_empty() {
        items.push(Item { t: last_t.unwrap_or(0.0), events: pending });
    }
    items
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emit::{record, test_motion, EmitFormat};

    #[test]
    fn schedules_keep_the_record_s_times() {
        let (sea, rao) = test_motion();
        let kmb = record(EmitFormat::Kmb, &sea, &rao, 50.0, 2.0).unwrap();
        let items = raw(&kmb, MruFormat::Kmb, Tss1Accel::Ignore, 10.0);
        assert_eq!(items.len(), 100);
        assert!((items[99].t - 99.0 / 50.0).abs() < 1e-6, "KMB keeps its own 50 Hz spacing");
        let tss = record(EmitFormat::Tss1, &sea, &rao, 50.0, 2.0).unwrap();
        let items = raw(&tss, MruFormat::Tss1, Tss1Accel::Ignore, 50.0);
        assert!((items[99].t - 99.0 / 50.0).abs() < 1e-9);
        let text = String::from_utf8(record(EmitFormat::Csv, &sea, &rao, 50.0, 2.0).unwrap()).unwrap();
        let items = csv(&format!("{text}junk\n1.0,0\n"));
        assert_eq!(items.len(), 101);
        assert!(matches!(items[100].events[..], [Decoded::Error(_), Decoded::Error(_)]));
    }
}
