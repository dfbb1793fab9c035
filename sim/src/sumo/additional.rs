//! Additional files as a run gives them to SUMO: copies in the run's work
//! folder in which every file an element would write (detector, meandata,
//! probe and calibrator outputs, saved states) goes into the work folder,
//! and every file an element reads (`include`, rerouter and variable speed
//! sign definitions) is an absolute path. SUMO writes outputs beside the
//! additional file otherwise, which would be outside the run's `--out`.

use quick_xml::events::attributes::Attribute;
use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, Writer};
use std::path::{Path, PathBuf};

/// Attributes that name a file an element writes.
fn is_output(element: &[u8], attribute: &[u8]) -> bool {
    match attribute {
        b"output" | b"dest" => true,
        b"file" => !reads_its_file(element),
        _ => false,
    }
}

/// Elements whose `file` attribute is an input.
fn reads_its_file(element: &[u8]) -> bool {
    matches!(element, b"rerouter" | b"variableSpeedSign" | b"vss")
}

/// The copy of additional file `source` (the `index`-th of the run) in
/// `work`, with outputs redirected into `work/outputs/`.
pub fn prepare(source: &Path, index: usize, work: &Path) -> Result<PathBuf, String> {
    let text = super::files::read_text(source)
        .map_err(|e| format!("cannot read the additional file {}: {e}", source.display()))?;
    let dir = source.parent().unwrap_or(Path::new("."));
    let outputs = work.join("outputs");
    std::fs::create_dir_all(&outputs)
        .map_err(|e| format!("cannot create {}: {e}", outputs.display()))?;
    let mut reader = Reader::from_str(&text);
    let mut writer = Writer::new(Vec::new());
    let mut redirected = 0usize;
    loop {
        let ev = reader.read_event().map_err(|e| {
            format!(
                "{}: not valid XML near byte {}: {e}",
                source.display(),
                reader.buffer_position()
            )
        })?;
        let out = match ev {
            Event::Eof => break,
            Event::Start(e) => Event::Start(rewrite(&e, dir, &outputs, index, &mut redirected)?),
            Event::Empty(e) => Event::Empty(rewrite(&e, dir, &outputs, index, &mut redirected)?),
            other => other,
        };
        writer
            .write_event(out)
            .map_err(|e| format!("writing the copy of {}: {e}", source.display()))?;
    }
    let name = source
        .file_name()
        .map(|n| n.to_string_lossy().trim_end_matches(".gz").to_string())
        .unwrap_or_else(|| "additional.xml".into());
    let copy = work.join(format!("additional{index}_{name}"));
    std::fs::write(&copy, writer.into_inner())
        .map_err(|e| format!("cannot write {}: {e}", copy.display()))?;
    Ok(copy)
}

/// One element with its file attributes rewritten.
fn rewrite(
    e: &BytesStart<'_>,
    dir: &Path,
    outputs: &Path,
    index: usize,
    redirected: &mut usize,
) -> Result<BytesStart<'static>, String> {
    let element = e.name().as_ref().to_vec();
    let mut copy = BytesStart::new(String::from_utf8_lossy(&element).into_owned());
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        let key = a.key.as_ref().to_vec();
        let is_input = key == b"href" || (key == b"file" && reads_its_file(&element));
        if !is_output(&element, &key) && !is_input {
            copy.push_attribute(Attribute {
                key: quick_xml::name::QName(&key),
                value: a.value.clone(),
            });
            continue;
        }
        let value = a
            .unescape_value()
            .map_err(|err| format!("bad value: {err}"))?
            .into_owned();
        let path = if is_input {
            dir.join(&value)
        } else {
            *redirected += 1;
            let base = Path::new(&value)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "output.xml".into());
            outputs.join(format!("{index}_{redirected}_{base}"))
        };
        let key = String::from_utf8_lossy(&key).into_owned();
        copy.push_attribute((key.as_str(), path.display().to_string().as_str()));
    }
    Ok(copy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_go_to_the_work_folder_and_inputs_become_absolute() {
        let src = tempfile::tempdir().unwrap();
        let work = tempfile::tempdir().unwrap();
        let add = src.path().join("det.add.xml");
        std::fs::write(
            &add,
            r#"<additional>
    <vType id="slow" tau="2.5" accel="1.2"/>
    <inductionLoop id="d0" lane="a_0" pos="5" period="60" file="det.out.xml"/>
    <edgeData id="m" period="300" file="../outside/edges.xml"/>
    <rerouter id="rr" edges="a" file="rerouter.def.xml"/>
    <include href="more.add.xml"/>
    <tlLogic id="J" programID="fixed" offset="0" type="static"><phase duration="30" state="Gr"/></tlLogic>
</additional>"#,
        )
        .unwrap();
        let copy = prepare(&add, 2, work.path()).unwrap();
        assert_eq!(copy, work.path().join("additional2_det.add.xml"));
        let text = std::fs::read_to_string(&copy).unwrap();
        let out = work.path().join("outputs");
        assert!(
            text.contains(&format!(
                "file=\"{}\"",
                out.join("2_1_det.out.xml").display()
            )),
            "{text}"
        );
        assert!(
            text.contains(&format!("file=\"{}\"", out.join("2_2_edges.xml").display())),
            "{text}"
        );
        assert!(text.contains(&format!(
            "file=\"{}\"",
            src.path().join("rerouter.def.xml").display()
        )));
        assert!(text.contains(&format!(
            "href=\"{}\"",
            src.path().join("more.add.xml").display()
        )));
        assert!(
            text.contains(r#"<vType id="slow" tau="2.5" accel="1.2"/>"#),
            "{text}"
        );
        assert!(
            text.contains(r#"<phase duration="30" state="Gr"/>"#),
            "{text}"
        );
        std::fs::write(&add, "<additional><vType").unwrap();
        assert!(
            prepare(&add, 0, work.path())
                .unwrap_err()
                .contains("det.add.xml")
        );
    }
}
