//! AFL++ target: any bytes, read as a MessagePack dataset, give a dataset or an error, never a
//! panic; a dataset read writes back and reads again to the same dataset.

use std::path::Path;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let Ok(d) = pamdp_core::io::read_msgpack_from(data, Path::new("fuzz.msgpack")) else {
            return;
        };
        let mut out = Vec::new();
        pamdp_core::io::write_msgpack_to(&d, &mut out, Path::new("out.msgpack")).expect("writes");
        let again = pamdp_core::io::read_msgpack_from(&out[..], Path::new("again.msgpack"))
            .expect("reads back");
        assert_eq!(again, d);
        let _ = pamdp_core::audit::audit(&d, &Default::default());
    });
}
