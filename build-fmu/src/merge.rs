//! `build-fmu merge A.fmu B.fmu --out C.fmu`: one FMU with the binaries of
//! FMUs of the same model built on different machines (for different
//! platforms). They must have the same GUID (instantiation token) and the
//! same model description; their files must agree, but for the binaries'
//! platform folders, which are united, and the documentation, which is
//! taken from the first (it holds figures computed where it was built).

use std::path::Path;

use crate::archive;

/// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of a model description.
fn guid(xml: &str) -> Option<&str> {
    ["guid=\"", "instantiationToken=\""].iter().find_map(|key| {
        let start = xml.find(key)? + key.len();
        let end = start + xml[start..].find('"')?;
        Some(&xml[start..end])
    })
}

/// The entries of `out`: those of `a`, then those of `b` that `a` lacks.
pub fn merged(
    a: &[(String, Vec<u8>)],
    b: &[(String, Vec<u8>)],
    names: (&str, &str),
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let description = |entries: &[(String, Vec<u8>)], name: &str| -> Result<String, String> {
        let (_, bytes) = entries
            .iter()
            .find(|(n, _)| n == "modelDescription.xml")
            .ok_or_else(|| format!("{name} has no modelDescription.xml: not an FMU"))?;
        String::from_utf8(bytes.clone())
            .map_err(|_| format!("{name}: modelDescription.xml is not UTF-8"))
    };
    let (xa, xb) = (description(a, names.0)?, description(b, names.1)?);
    let (ga, gb) = (guid(&xa), guid(&xb));
    if ga != gb {
        return Err(format!(
            "{} has GUID {}, {} has {}: FMUs of different models or builds cannot be merged",
            names.0,
            ga.unwrap_or("(none)"),
            names.1,
            gb.unwrap_or("(none)")
        ));
    }
    if xa != xb {
        return Err(format!(
            "{} and {} have the same GUID but different model descriptions (of different FMI versions?): they cannot be merged",
            names.0, names.1
        ));
    }
    let mut out: Vec<(String, Vec<u8>)> = a.to_vec();
    for (name, bytes) in b {
        match a.iter().find(|(n, _)| n == name) {
            None => out.push((name.clone(), bytes.clone())),
            Some((_, mine)) if mine == bytes => {}
            Some(_) if name.starts_with("documentation/") => {
                println!("  {name}: differs, kept from {}", names.0);
            }
            Some(_) => {
                return Err(format!(
                    "both hold {name}, with different bytes: {}",
                    if name.starts_with("binaries/") {
                        "two builds for the same platform"
                    } else {
                        "the FMUs do not agree"
                    }
                ))
            }
        }
    }
    Ok(out)
}

/// Merges the FMUs at `a` and `b` into `out`.
pub fn merge(a: &Path, b: &Path, out: &Path) -> Result<(), String> {
    let (ea, eb) = (archive::read_zip(a)?, archive::read_zip(b)?);
    let names = (a.display().to_string(), b.display().to_string());
    let entries = merged(&ea, &eb, (&names.0, &names.1))?;
    let borrowed: Vec<(String, &[u8])> = entries.iter().map(|(n, b)| (n.clone(), &b[..])).collect();
    archive::write_zip(out, &borrowed)?;
    println!("wrote {}", out.display());
    for (name, _) in entries.iter().filter(|(n, _)| n.starts_with("binaries/")) {
        println!("  {name}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmu(guid: &str, extra: &str, binary: (&str, &[u8])) -> Vec<(String, Vec<u8>)> {
        vec![
            (
                "modelDescription.xml".into(),
                format!("<fmiModelDescription fmiVersion=\"2.0\" guid=\"{guid}\"{extra}/>")
                    .into_bytes(),
            ),
            (binary.0.into(), binary.1.to_vec()),
            ("documentation/index.html".into(), b"doc".to_vec()),
        ]
    }

    #[test]
    fn the_binaries_of_two_platforms_are_united() {
        let a = fmu("{g}", "", ("binaries/linux64/M.so", b"elf"));
        let b = fmu("{g}", "", ("binaries/win64/M.dll", b"pe"));
        let m = merged(&a, &b, ("a", "b")).unwrap();
        let names: Vec<&str> = m.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/M.so",
                "documentation/index.html",
                "binaries/win64/M.dll"
            ]
        );
    }

    #[test]
    fn different_models_or_builds_are_refused() {
        let a = fmu("{g}", "", ("binaries/linux64/M.so", b"elf"));
        let e = merged(
            &a,
            &fmu("{h}", "", ("binaries/win64/M.dll", b"pe")),
            ("a", "b"),
        )
        .unwrap_err();
        assert!(e.contains("a has GUID {g}, b has {h}"), "{e}");
        let e = merged(
            &a,
            &fmu("{g}", " x=\"1\"", ("binaries/win64/M.dll", b"pe")),
            ("a", "b"),
        )
        .unwrap_err();
        assert!(e.contains("different model descriptions"), "{e}");
        let e = merged(
            &a,
            &fmu("{g}", "", ("binaries/linux64/M.so", b"other")),
            ("a", "b"),
        )
        .unwrap_err();
        assert!(
            e.contains("binaries/linux64/M.so") && e.contains("same platform"),
            "{e}"
        );
        let e = merged(&a, &[("x".into(), vec![])], ("a", "b")).unwrap_err();
        assert!(e.contains("b has no modelDescription.xml"), "{e}");
    }

    #[test]
    fn the_token_of_an_fmi3_description_is_read() {
        assert_eq!(
            guid("<fmiModelDescription fmiVersion=\"3.0\" instantiationToken=\"{t}\">"),
            Some("{t}")
        );
    }
}
