//! Byte inputs of a live MRU, each feeding one channel: UDP datagrams (one
//! datagram ends a frame) and a serial port (a stream in any chunks), with
//! I/O trouble reported on the same channel rather than ending the node.

use std::io::Read;
use std::net::SocketAddr;
use std::time::Duration;
use tokio::sync::mpsc;

/// What an input delivers.
#[derive(Debug)]
pub enum Chunk {
    Bytes {
        data: Vec<u8>,
        datagram: bool,
    },
    /// The input failed (it is retried); for the log.
    Trouble(String),
    /// The input works (again); for the log.
    Up(String),
}

/// Largest UDP datagram read.
const DATAGRAM: usize = 65_536;

/// Binds the UDP socket (so that a bad address fails at start-up).
pub async fn bind_udp(addr: SocketAddr) -> Result<tokio::net::UdpSocket, String> {
    tokio::net::UdpSocket::bind(addr).await.map_err(|e| format!("cannot bind UDP {addr}: {e}"))
}

/// Forwards every datagram until the receiver is gone.
pub async fn read_udp(socket: tokio::net::UdpSocket, tx: mpsc::Sender<Chunk>) {
    let mut buf = vec![0u8; DATAGRAM];
    loop {
        let chunk = match socket.recv_from(&mut buf).await {
            Ok((n, _from)) => Chunk::Bytes { data: buf[..n].to_vec(), datagram: true },
            Err(e) => {
                // ICMP errors and the like: report, pause, go on.
                let c = Chunk::Trouble(format!("UDP receive: {e}"));
                tokio::time::sleep(Duration::from_millis(100)).await;
                c
            }
        };
        if tx.send(chunk).await.is_err() {
            return;
        }
    }
}

/// Reads the serial port on its own thread (8N1, no flow control),
/// reopening it a second after any failure, until the receiver is gone.
pub fn spawn_serial(
    device: String,
    baud: u32,
    tx: mpsc::Sender<Chunk>,
) -> std::io::Result<std::thread::JoinHandle<()>> {
    std::thread::Builder::new().name("mru-serial".into()).spawn(move || {
        let mut buf = [0u8; 4096];
        while !tx.is_closed() {
            let opened = serialport::new(&device, baud)
                .data_bits(serialport::DataBits::Eight)
                .parity(serialport::Parity::None)
                .stop_bits(serialport::StopBits::One)
                .flow_control(serialport::FlowControl::None)
                .timeout(Duration::from_millis(100))
                .open();
            let mut port = match opened {
                Ok(p) => p,
                Err(e) => {
                    if tx.blocking_send(Chunk::Trouble(format!("cannot open {device}: {e}"))).is_err() {
                        return;
                    }
                    std::thread::sleep(Duration::from_secs(1));
                    continue;
                }
            };
            if tx.blocking_send(Chunk::Up(format!("{device} open at {baud} baud"))).is_err() {
                return;
            }
            loop {
                match port.read(&mut buf) {
                    Ok(0) => continue,
                    Ok(n) => {
                        if tx.blocking_send(Chunk::Bytes { data: buf[..n].to_vec(), datagram: false }).is_err() {
                            return;
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                        if tx.is_closed() {
                            return;
                        }
                    }
                    Err(e) => {
                        if tx.blocking_send(Chunk::Trouble(format!("{device} read: {e}"))).is_err() {
                            return;
                        }
                        std::thread::sleep(Duration::from_secs(1));
                        break;
                    }
                }
            }
        }
    })
}
