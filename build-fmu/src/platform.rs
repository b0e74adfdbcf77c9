//! Where a library built for a Rust target goes in an FMU: FMI 2.0's
//! platform folders (`binaries/win64/`, FMI 2.0.4 section 2.3) and FMI 3.0's
//! `<arch>-<os>` (`binaries/x86_64-windows/`, FMI 3.0.2 section 2.5.1.4), and
//! the library's suffix.

/// A target as the FMUs name it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Platform {
    /// The Rust target triple.
    pub triple: String,
    /// FMI 2.0's platform folder, when FMI 2.0 names one (it has none for
    /// ARM or RISC-V).
    pub fmi2: Option<&'static str>,
    /// FMI 3.0's platform tuple.
    pub fmi3: String,
    /// The shared library's file suffix (`.so`, `.dll`, `.dylib`).
    pub suffix: &'static str,
}

/// The platform of Rust target `triple` (`<arch>-<vendor>-<os>[-<env>]`).
pub fn of_triple(triple: &str) -> Result<Platform, String> {
    let parts: Vec<&str> = triple.split('-').collect();
    if parts.len() < 3 {
        return Err(format!(
            "{triple:?} is not a target triple (<arch>-<vendor>-<os>[-<env>], e.g. x86_64-unknown-linux-gnu)"
        ));
    }
    let arch = match parts[0] {
        "x86_64" => "x86_64",
        "i686" | "i586" | "i386" => "x86",
        "aarch64" | "arm64" => "aarch64",
        a if a.starts_with("armv7") || a.starts_with("thumbv7") || a == "arm" => "aarch32",
        "riscv64gc" | "riscv64" => "riscv64",
        a if a.starts_with("riscv32") => "riscv32",
        "powerpc64" | "powerpc64le" => "ppc64",
        "powerpc" => "ppc32",
        other => {
            return Err(format!(
                "{triple}: FMI 3.0 names no architecture for {other}"
            ))
        }
    };
    let os_part = parts[2..].join("-");
    let (os, suffix) = if os_part.starts_with("linux") {
        ("linux", ".so")
    } else if os_part.starts_with("windows") {
        ("windows", ".dll")
    } else if os_part.starts_with("darwin") {
        ("darwin", ".dylib")
    } else {
        return Err(format!(
            "{triple}: FMI names platforms for Linux, Windows and macOS (darwin) only"
        ));
    };
    let fmi2 = match (os, arch) {
        ("linux", "x86_64") => Some("linux64"),
        ("linux", "x86") => Some("linux32"),
        ("windows", "x86_64") => Some("win64"),
        ("windows", "x86") => Some("win32"),
        ("darwin", "x86_64") => Some("darwin64"),
        ("darwin", "x86") => Some("darwin32"),
        _ => None,
    };
    Ok(Platform {
        triple: triple.to_owned(),
        fmi2,
        fmi3: format!("{arch}-{os}"),
        suffix,
    })
}

/// The platform this tool runs on (and builds for without `--target`).
pub fn host() -> Platform {
    let triple = match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "x86_64-unknown-linux-gnu",
        ("aarch64", "linux") => "aarch64-unknown-linux-gnu",
        ("x86_64", "windows") => "x86_64-pc-windows-msvc",
        ("aarch64", "macos") => "aarch64-apple-darwin",
        ("x86_64", "macos") => "x86_64-apple-darwin",
        _ => "x86_64-unknown-linux-gnu",
    };
    of_triple(triple).expect("a known host")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_targets_map_to_both_versions_platforms() {
        for (triple, fmi2, fmi3, suffix) in [
            (
                "x86_64-unknown-linux-gnu",
                Some("linux64"),
                "x86_64-linux",
                ".so",
            ),
            (
                "x86_64-unknown-linux-musl",
                Some("linux64"),
                "x86_64-linux",
                ".so",
            ),
            (
                "i686-unknown-linux-gnu",
                Some("linux32"),
                "x86-linux",
                ".so",
            ),
            ("aarch64-unknown-linux-gnu", None, "aarch64-linux", ".so"),
            (
                "x86_64-pc-windows-msvc",
                Some("win64"),
                "x86_64-windows",
                ".dll",
            ),
            (
                "x86_64-pc-windows-gnu",
                Some("win64"),
                "x86_64-windows",
                ".dll",
            ),
            ("i686-pc-windows-msvc", Some("win32"), "x86-windows", ".dll"),
            ("aarch64-pc-windows-msvc", None, "aarch64-windows", ".dll"),
            (
                "x86_64-apple-darwin",
                Some("darwin64"),
                "x86_64-darwin",
                ".dylib",
            ),
            ("aarch64-apple-darwin", None, "aarch64-darwin", ".dylib"),
            ("riscv64gc-unknown-linux-gnu", None, "riscv64-linux", ".so"),
        ] {
            let p = of_triple(triple).unwrap();
            assert_eq!(
                (p.fmi2, p.fmi3.as_str(), p.suffix),
                (fmi2, fmi3, suffix),
                "{triple}"
            );
        }
    }

    #[test]
    fn what_fmi_names_no_platform_for_is_refused() {
        for (triple, why) in [
            ("wasm32-unknown-unknown", "no architecture"),
            ("x86_64-unknown-freebsd", "Linux, Windows and macOS"),
            ("linux", "not a target triple"),
        ] {
            let e = of_triple(triple).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
    }

    #[test]
    fn this_machine_is_x86_64_linux() {
        // The machine the project is built and tested on.
        if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
            assert_eq!(host().fmi3, "x86_64-linux");
        }
    }
}
