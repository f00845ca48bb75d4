//! Request/response over real shared memory: many requests in flight are all answered, in the
//! requests' order, by a server that answers only once per cycle (as the controller does).

use std::time::Duration;

use shared_types::ipc::{self, Rpc, RPC_IN_FLIGHT};
use shared_types::{ParamRequest, ParamResponse};

const SERVICE: Rpc<ParamRequest, ParamResponse> = Rpc::new("holdfast/test/rpc_in_flight");

#[test]
fn call_all_answers_more_requests_than_are_in_flight_in_order() {
    let config = ipc::config_for_prefix(&format!("hf_rpc_{}_", std::process::id())).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (ready_tx, ready) = std::sync::mpsc::channel();
    let server = {
        let (config, stop) = (config.clone(), stop.clone());
        std::thread::spawn(move || {
            let node = ipc::create_node("rpc-server", &config).unwrap();
            let server = SERVICE.server(&node).unwrap();
            ready_tx.send(()).unwrap();
            let mut cycles = 0;
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                // One serve per 20 ms "cycle".
                if server
                    .serve(|req| ParamResponse {
                        count: req.index * 2,
                        ..Default::default()
                    })
                    .unwrap()
                    > 0
                {
                    cycles += 1;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            cycles
        })
    };
    // Requests sent before the server exists are not kept for it.
    ready.recv().unwrap();
    let node = ipc::create_node("rpc-client", &config).unwrap();
    let client = SERVICE.client(&node).unwrap();
    let n = 2 * RPC_IN_FLIGHT as u32 + 5;
    let requests: Vec<ParamRequest> = (0..n)
        .map(|i| ParamRequest {
            index: i,
            ..Default::default()
        })
        .collect();
    let answers = client.call_all(&requests, Duration::from_secs(5)).unwrap();
    assert_eq!(
        answers.iter().map(|a| a.count).collect::<Vec<_>>(),
        (0..n).map(|i| i * 2).collect::<Vec<_>>()
    );
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    let cycles = server.join().unwrap();
    // Batches of RPC_IN_FLIGHT, not one request per cycle.
    assert!(cycles <= 2 * 3, "{cycles} serving cycles for {n} requests");
}
