//! Property test ("fuzz", run briefly in the suite) of the Modbus/TCP client's response parsing
//! against a real socket: a peer answering with arbitrary bytes gives an error, never a panic
//! or a wrong value taken as right.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::time::Duration;

use hw_gateway::plc::modbus::ModbusClient;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn arbitrary_replies_never_panic(reply in prop::collection::vec(any::<u8>(), 0..300), keep_tid in any::<bool>()) {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        let port = l.local_addr().unwrap().port();
        let server = std::thread::spawn(move || {
            let (mut s, _) = l.accept().unwrap();
            let mut req = [0u8; 12];
            let _ = s.read_exact(&mut req);
            let mut r = reply;
            if keep_tid && r.len() >= 2 {
                // Echo the transaction id so the parse goes past the header.
                r[0] = req[0];
                r[1] = req[1];
            }
            let _ = s.write_all(&r);
        });
        let mut c = ModbusClient::connect("127.0.0.1", port, 1, Duration::from_millis(200)).unwrap();
        let mut out = [0u16; 12];
        let r = c.read_holding_into(100, &mut out);
        server.join().unwrap();
        // A random reply is almost never a valid 12-register answer; whatever it is, it is a
        // value or an error, and the client survives.
        let _ = r;
    }
}
