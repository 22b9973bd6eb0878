//! The C test programs (tests/c/*.c): compiled against the checked-in
//! header and linked with libvp4d, run, and run under valgrind or under
//! AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer.

use std::path::Path;
use std::process::Command;

/// Compiles `tests/c/<source>` to `out` as strict C99, with `link`'s
/// arguments (the static library, or `-L ... -lvp4d` and an rpath).
pub fn compile(source: &str, out: &Path, link: &[&str]) {
    compile_with(Path::new(source), out, &[], link);
}

/// The sanitizer flags: ASan (LeakSanitizer comes with it) and UBSan,
/// every UBSan finding fatal (UBSan only prints by default, and a run
/// that merely prints would pass on its exit code).
pub const SANITIZE: [&str; 3] =
    ["-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-fno-sanitize-recover=undefined"];

/// What a sanitizer prints when it reports; a sanitized run whose stderr
/// holds one of these failed, whatever its exit code.
pub const SANITIZER_REPORTS: [&str; 3] = ["ERROR: AddressSanitizer", "runtime error:", "LeakSanitizer"];

/// Compiles `source` (a file in tests/c, or any absolute path) as
/// [`compile`] does, with the [`SANITIZE`] flags, so that the program and
/// the sanitizer runtimes link together.
pub fn compile_sanitized(source: &Path, out: &Path, link: &[&str]) {
    compile_with(source, out, &SANITIZE, link);
}

fn compile_with(source: &Path, out: &Path, flags: &[&str], link: &[&str]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g", "-pthread"])
        .args(flags)
        .arg("-I")
        .arg(root.join("include"))
        // An absolute `source` replaces the folder.
        .arg(root.join("tests/c").join(source))
        .arg("-o")
        .arg(out)
        .args(link)
        .args(["-lm", "-ldl", "-lpthread"]);
    let status = cmd.status().expect("cc runs");
    assert!(status.success(), "compiling {} failed: {cmd:?}", source.display());
}

/// Runs a C test program; its stdout, which must report `success`.
pub fn run(cmd: &mut Command, success: &str) -> String {
    let out = cmd.output().expect("the C program runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains(success), "{stdout}\n{stderr}");
    stdout
}

/// `valgrind` set to fail on memory errors and definite leaks, when it is
/// installed; without it `None`, which CI (where it is installed) refuses.
pub fn valgrind(what: &str) -> Option<Command> {
    if Command::new("valgrind").arg("--version").output().is_ok_and(|o| o.status.success()) {
        let mut cmd = Command::new("valgrind");
        cmd.args(["--error-exitcode=1", "--leak-check=full", "--errors-for-leak-kinds=definite", "--quiet"]);
        Some(cmd)
    } else {
        assert!(std::env::var_os("CI").is_none(), "CI must run {what} under valgrind");
        None
    }
}

/// Sets the sanitizers' options on `cmd`: leaks reported, the first error
/// fatal, stack traces for UBSan. Any options of the caller's environment
/// are replaced, so that a developer's settings cannot turn checks off.
pub fn sanitizer_env(cmd: &mut Command) -> &mut Command {
    cmd.env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0:halt_on_error=1")
        .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
        .env_remove("LSAN_OPTIONS")
}

/// Runs a sanitized C program: it must exit 0, print `success` and leave
/// no sanitizer report on stderr; its stdout.
pub fn run_sanitized(cmd: &mut Command, success: &str) -> String {
    let out = sanitizer_env(cmd).output().expect("the sanitized C program runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed ({}):\n{stdout}\n{stderr}", out.status);
    for report in SANITIZER_REPORTS {
        assert!(!stderr.contains(report), "{cmd:?}: a sanitizer reported ({report:?}):\n{stderr}");
    }
    assert!(stdout.contains(success), "{stdout}\n{stderr}");
    stdout
}

/// Whether cc can build and run a program with the [`SANITIZE`] flags
/// (libasan and libubsan installed, and a kernel that lets ASan map its
/// shadow memory); without them `false` and a message, which CI refuses.
pub fn sanitizers_available(what: &str, dir: &Path) -> bool {
    let (source, exe) = (dir.join("sanitizers_probe.c"), dir.join("sanitizers_probe"));
    std::fs::write(&source, "int main(void) { return 0; }\n").expect("writes the probe");
    let built =
        Command::new("cc").args(SANITIZE).arg(&source).arg("-o").arg(&exe).output().is_ok_and(|o| o.status.success());
    let ran = built && sanitizer_env(&mut Command::new(&exe)).output().is_ok_and(|o| o.status.success());
    if !ran {
        assert!(std::env::var_os("CI").is_none(), "CI must run {what} under ASan and UBSan (libasan, libubsan)");
        eprintln!("skipped: cc cannot build and run with {SANITIZE:?} (libasan, libubsan missing?)");
    }
    ran
}
