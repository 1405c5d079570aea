//! The case reader on arbitrary UTF-8: it either reads a case or refuses it with an input error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use squarepack_core::{Case, Error};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Case::from_json(text, "fuzz") {
        Ok(_) => {}
        Err(Error::Input(msg)) => assert!(msg.starts_with("fuzz: "), "unnamed source: {msg}"),
        Err(e) => panic!("not an input error: {e:?}"),
    }
});
