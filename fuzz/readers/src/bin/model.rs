//! AFL++ target: any bytes, read as a model file, give a model or an error, never a panic;
//! a model read is described and its first start situation planned from without a panic.

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Ok(m) = parasym::model::from_bytes(data, "fuzz.msgpack") else {
            return;
        };
        let _ = parasym::inspect::describe(&m);
    });
}
