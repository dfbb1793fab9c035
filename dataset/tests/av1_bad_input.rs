//! Bad Argoverse 1 CSVs are errors naming the file, the line or track and
//! the bound, never a panic, a quadratic scan or an allocation of tracks x
//! timestamps the file does not hold.

use trafficloop_dataset::av1;

const HEADER: &str = "TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME\n";

fn uuid(n: u64) -> String {
    format!("00000000-0000-0000-0000-{n:012}")
}

/// A valid scene: one AGENT track of 25 steps at 10 Hz.
fn rows() -> Vec<String> {
    (0..25)
        .map(|k| {
            format!(
                "{:.1},{},AGENT,{}.0,0.0,PIT",
                10.0 + k as f64 * 0.1,
                uuid(1),
                k
            )
        })
        .collect()
}

fn rejects(name: &str, rows: &[String], fragments: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.csv"));
    std::fs::write(&path, format!("{HEADER}{}\n", rows.join("\n"))).unwrap();
    let msg = av1::read_csv(&path, 20).expect_err(name).to_string();
    assert!(msg.contains(&format!("{name}.csv")), "{name}: {msg}");
    for f in fragments {
        assert!(msg.contains(f), "{name}: `{f}` not in {msg}");
    }
}

#[test]
fn bad_values_and_sizes_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let ok = dir.path().join("ok.csv");
    std::fs::write(&ok, format!("{HEADER}{}\n", rows().join("\n"))).unwrap();
    av1::read_csv(&ok, 20).unwrap();

    let mut r = rows();
    r[3] = r[3].replace(",3.0,", ",NaN,");
    rejects("nan", &r, &["line 5", "X is NaN"]);

    let mut r = rows();
    r[4] = r[4].replace(",4.0,", ",1e300,");
    rejects("far", &r, &["line 6", "X is 1e300"]);

    let mut r = rows();
    r[2] = r[1].clone();
    rejects("duplicate", &r, &["two rows at TIMESTAMP"]);

    // 25 timestamps a microsecond apart: no step.
    let r: Vec<String> = (0..25)
        .map(|k| format!("{},{},AGENT,{k}.0,0.0,PIT", 10.0 + k as f64 * 1e-6, uuid(1)))
        .collect();
    rejects("step", &r, &["a step of", "expected 0.001 to 60 s"]);

    // 2000 one-row tracks at 2000 timestamps: 4 M states from a 170 kB file.
    let r: Vec<String> = (0..2000)
        .map(|k| {
            let ty = if k == 0 { "AGENT" } else { "OTHERS" };
            format!("{:.1},{},{ty},0.0,0.0,PIT", k as f64 * 0.1, uuid(k))
        })
        .collect();
    rejects(
        "states",
        &r,
        &["2000 tracks x 2000 timestamps", "at most 2000000"],
    );

    // The largest track number and a non-numeric id: was an overflow.
    let mut r = rows();
    for row in &mut r {
        *row = row.replace(&uuid(1), &uuid(u32::MAX as u64));
    }
    r.push("10.0,not-a-number-id,OTHERS,5.0,5.0,PIT".to_string());
    rejects("ids", &r, &["32-bit agent ids"]);
}
