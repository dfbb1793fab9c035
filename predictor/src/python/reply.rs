//! A `prediction` reply checked against its request and turned into
//! [`Forecast`]s in world coordinates.

use super::frame::Frame;
use super::wire::Message;
use arrow::array::{Array, FixedSizeListArray, Float64Array, ListArray, RecordBatch};
use arrow::compute::cast;
use arrow::datatypes::DataType;
use trafficloop_core::{Forecast, ForecastRequest};

/// How far a target's mode probabilities may sum from 1.
pub const PROBABILITY_SUM_TOLERANCE: f64 = 1e-6;

/// A reply that is not what the request asked for: which array, what is
/// wrong, what was expected.
pub type ReplyError = String;

/// The float64 values of column `name` of the `prediction` table, flattened
/// (a plain column, or a list / fixed-size list column of one row per mode).
fn column(batch: &RecordBatch, name: &str) -> Result<Option<Vec<f64>>, ReplyError> {
    let Some(col) = batch.column_by_name(name) else {
        return Ok(None);
    };
    let values = match col.data_type() {
        DataType::FixedSizeList(_, _) => col
            .as_any()
            .downcast_ref::<FixedSizeListArray>()
            .expect("fixed-size list")
            .values()
            .clone(),
        DataType::List(_) => col
            .as_any()
            .downcast_ref::<ListArray>()
            .expect("list")
            .values()
            .clone(),
        _ => col.clone(),
    };
    let values = cast(&values, &DataType::Float64)
        .map_err(|e| format!("column `{name}` is not numeric ({e})"))?;
    let values = values
        .as_any()
        .downcast_ref::<Float64Array>()
        .expect("cast to f64");
    if values.null_count() > 0 || col.null_count() > 0 {
        return Err(format!("column `{name}` has nulls"));
    }
    Ok(Some(values.values().to_vec()))
}

/// Decodes a prediction for `requests` (targets of all scenes, in order).
pub fn decode_prediction(
    msg: &Message,
    requests: &[(&ForecastRequest<'_>, Frame)],
) -> Result<Vec<Vec<Forecast>>, ReplyError> {
    if msg.kind() != "prediction" {
        return Err(format!("a `{}` message; expected `prediction`", msg.kind()));
    }
    let dim = |n: &str| {
        msg.field(n)
            .and_then(|v| v.parse::<usize>().ok())
            .ok_or_else(|| format!("header has no count `{n}`"))
    };
    let (n, k, t) = (dim("n")?, dim("k")?, dim("t")?);
    let targets: usize = requests.iter().map(|(r, _)| r.targets.len()).sum();
    if n != targets {
        return Err(format!(
            "modes has {n} rows for {targets} targets: expected one forecast per target, \
             scene by scene in `scene.targets` order (shape [N, K, T, 2] with N = {targets})"
        ));
    }
    let (horizon, max_modes) = requests
        .first()
        .map_or((t, k), |(r, _)| (r.horizon, r.modes));
    if t != horizon {
        return Err(format!(
            "modes has T = {t} steps; expected the horizon {horizon} ([N, K, T, 2])"
        ));
    }
    if k == 0 || k > max_modes {
        return Err(format!(
            "modes has K = {k} modes; expected 1 to {max_modes} (scene.num_modes)"
        ));
    }
    let table = msg.table("prediction").ok_or("no `prediction` table")?;
    let probs = column(table, "probability")?.ok_or("no `probability` column")?;
    let xy = column(table, "xy")?.ok_or("no `xy` column")?;
    expect_len("probabilities", &probs, [n, k, 1, 1])?;
    expect_len("modes", &xy, [n, k, t, 2])?;
    let std = column(table, "std_xy")?;
    if let Some(s) = &std {
        expect_len("std", s, [n, k, t, 2])?;
    }
    let mut out = Vec::with_capacity(requests.len());
    let mut row = 0;
    for (req, frame) in requests {
        let mut list = Vec::with_capacity(req.targets.len());
        for &id in req.targets {
            let name = || format!("scene {} track {id}", req.scene.id);
            let p = &probs[row * k..(row + 1) * k];
            check_probabilities(p)
                .map_err(|e| format!("probabilities[{row}] ({}): {e}", name()))?;
            let span = row * k * t * 2..(row + 1) * k * t * 2;
            let m = &xy[span.clone()];
            if let Some(i) = m.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "modes[{row}] ({}) has {} in {} at mode {}, step {}: expected finite metres",
                    name(),
                    m[i],
                    ["x", "y"][i % 2],
                    i / (2 * t),
                    (i / 2) % t
                ));
            }
            let trajectories = (0..k)
                .map(|mk| {
                    (mk * t..(mk + 1) * t)
                        .map(|j| frame.point_to_world(m[2 * j], m[2 * j + 1]))
                        .collect()
                })
                .collect();
            let std_devs = match &std {
                Some(s) => Some(
                    std_rows(&s[span], k, t, frame)
                        .map_err(|e| format!("std[{row}] ({}): {e}", name()))?,
                ),
                None => None,
            };
            list.push(Forecast {
                agent: id,
                modes: trajectories,
                probabilities: p.to_vec(),
                std_devs,
            });
            row += 1;
        }
        out.push(list);
    }
    Ok(out)
}

fn expect_len(name: &str, v: &[f64], shape: [usize; 4]) -> Result<(), ReplyError> {
    let want: usize = shape.iter().product();
    if v.len() != want {
        return Err(format!(
            "`{name}` has {} values; expected {want} (shape {shape:?})",
            v.len()
        ));
    }
    Ok(())
}

fn check_probabilities(p: &[f64]) -> Result<(), ReplyError> {
    if let Some(v) = p.iter().find(|v| !v.is_finite() || **v < 0.0) {
        return Err(format!("has {v}; expected finite values >= 0"));
    }
    let sum: f64 = p.iter().sum();
    if (sum - 1.0).abs() > PROBABILITY_SUM_TOLERANCE {
        return Err(format!(
            "sums to {sum}; expected 1 (within {PROBABILITY_SUM_TOLERANCE}) over the K modes"
        ));
    }
    Ok(())
}

fn std_rows(
    s: &[f64],
    k: usize,
    t: usize,
    frame: &Frame,
) -> Result<Vec<Vec<(f64, f64)>>, ReplyError> {
    if let Some(v) = s.iter().find(|v| !v.is_finite() || **v < 0.0) {
        return Err(format!("has {v}; expected finite values >= 0 (metres)"));
    }
    Ok((0..k)
        .map(|mk| {
            (mk * t..(mk + 1) * t)
                .map(|j| frame.std_to_world(s[2 * j], s[2 * j + 1]))
                .collect()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::python::columns::{f64s, table};
    use arrow::array::ArrayRef;
    use arrow::datatypes::Field;
    use std::sync::Arc;
    use trafficloop_core::geom::P2;
    use trafficloop_core::map::MapSpec;
    use trafficloop_core::{AgentId, Map, Scene};

    fn rows(flat: Vec<f64>, width: i32) -> ArrayRef {
        Arc::new(FixedSizeListArray::new(
            Arc::new(Field::new_list_field(DataType::Float64, false)),
            width,
            Arc::new(Float64Array::from(flat)),
            None,
        ))
    }

    fn scene() -> Scene {
        Scene {
            id: "s".into(),
            map: Arc::new(Map::build(MapSpec::default()).unwrap()),
            dt: 0.1,
            obs_steps: 1,
            fut_steps: 2,
            tracks: vec![],
            focal: AgentId(4),
            scored: vec![AgentId(4)],
            ego: None,
        }
    }

    fn reply(probs: Vec<f64>, xy: Vec<f64>, std: Option<Vec<f64>>) -> Message {
        let mut cols = vec![("probability", f64s(probs)), ("xy", rows(xy, 4))];
        if let Some(s) = std {
            cols.push(("std_xy", rows(s, 4)));
        }
        let mut m = Message::new(
            "prediction",
            &[("n", "1".into()), ("k", "2".into()), ("t", "2".into())],
        );
        m.push("prediction", table(cols));
        m
    }

    #[test]
    fn modes_and_std_come_back_in_world_coordinates() {
        let s = scene();
        let req = ForecastRequest {
            scene: &s,
            targets: &s.scored,
            horizon: 2,
            modes: 6,
        };
        let frame = Frame::new(P2::new(10.0, 20.0), std::f64::consts::FRAC_PI_2);
        let msg = reply(
            vec![0.25, 0.75],
            vec![1.0, 0.0, 2.0, 0.0, 0.0, 1.0, 0.0, 2.0],
            Some(vec![1.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5]),
        );
        let out = decode_prediction(&msg, &[(&req, frame)]).unwrap();
        let f = &out[0][0];
        assert_eq!(f.agent, AgentId(4));
        assert_eq!(f.probabilities, vec![0.25, 0.75]);
        // Local +x is world +y under a quarter turn.
        assert!((f.modes[0][1] - P2::new(10.0, 22.0)).norm() < 1e-12);
        assert!((f.modes[1][1] - P2::new(8.0, 20.0)).norm() < 1e-12);
        let std = f.std_devs.as_ref().unwrap();
        assert!((std[0][0].0).abs() < 1e-12 && (std[0][0].1 - 1.0).abs() < 1e-12);
        let bad = reply(vec![0.25, 0.75], vec![1.0; 8], Some(vec![-1.0; 8]));
        let e = decode_prediction(&bad, &[(&req, frame)]).unwrap_err();
        assert!(e.contains("std[0]") && e.contains(">= 0"), "{e}");
        let short = reply(vec![0.25, 0.75], vec![1.0; 8], None);
        let req3 = ForecastRequest { horizon: 3, ..req };
        let e = decode_prediction(&short, &[(&req3, frame)]).unwrap_err();
        assert!(e.contains("T = 2") && e.contains("horizon 3"), "{e}");
    }
}
