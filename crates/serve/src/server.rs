//! The listener: one thread per connection (a handful of robots, each stepping at tens of hertz,
//! is the load; a blocking socket answers fastest). Each connection is read as HTTP first:
//! `GET /healthz`, `GET /metadata`, `POST /style`, or a websocket upgrade that becomes a session.

use std::collections::HashMap;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use sha2::Digest;
use tungstenite::protocol::frame::coding::CloseCode;
use tungstenite::protocol::{CloseFrame, WebSocketConfig};
use tungstenite::Message;

use crate::session::{Request, Session, Shared};
use crate::wire;

/// Limits and access of a server.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    pub host: String,
    pub port: u16,
    /// Required from every client (`Authorization: Api-Key TOKEN`) when set; a bind address other
    /// than loopback needs one.
    pub token: Option<String>,
    pub max_sessions: usize,
    /// Requests per second a session may send (a burst of one second's worth is allowed).
    pub max_rate_hz: f64,
    /// Largest websocket message, in bytes.
    pub max_frame_bytes: usize,
    /// Serve the web console at `/` (its websocket at `/console`).
    pub ui: bool,
}

impl Default for ServeOptions {
    fn default() -> Self {
        Self {
            host: "127.0.0.1".into(),
            port: 8000,
            token: None,
            max_sessions: 64,
            max_rate_hz: 1000.0,
            max_frame_bytes: 1 << 20,
            ui: false,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("{0}")]
    Config(String),
    #[error("{what}: {source}")]
    Io { what: String, source: std::io::Error },
}

type Sessions = Mutex<HashMap<String, Arc<Mutex<Session>>>>;

/// A bound server; [`Server::run`] serves until [`Server::stopper`] is set.
pub struct Server {
    listener: TcpListener,
    common: Arc<Common>,
}

/// What the server and every connection thread share.
struct Common {
    shared: Arc<Shared>,
    opts: ServeOptions,
    sessions: Sessions,
    stop: Arc<AtomicBool>,
    /// Sessions opened so far (part of each new session id).
    counter: AtomicU64,
    /// Console pages open now.
    consoles: AtomicUsize,
}

/// Console pages open at once (each runs its own simulator).
const MAX_CONSOLES: usize = 8;

/// Longest HTTP request head, and the body of `POST /style`.
const MAX_HEAD: usize = 16 * 1024;
const MAX_BODY: usize = 64 * 1024;
/// How often a blocked read looks at the stop flag.
const POLL: Duration = Duration::from_millis(100);

impl Server {
    pub fn bind(shared: Arc<Shared>, opts: ServeOptions) -> Result<Self, ServeError> {
        if !(opts.max_rate_hz.is_finite() && opts.max_rate_hz > 0.0) {
            return Err(ServeError::Config(format!(
                "the request rate limit must be positive, got {}",
                opts.max_rate_hz
            )));
        }
        if opts.max_sessions == 0 {
            return Err(ServeError::Config("at least one session must be allowed".into()));
        }
        let addrs: Vec<SocketAddr> = (opts.host.as_str(), opts.port)
            .to_socket_addrs()
            .map_err(|e| ServeError::Config(format!("--host {}: {e}", opts.host)))?
            .collect();
        if addrs.iter().any(|a| !a.ip().is_loopback()) && opts.token.as_deref().is_none_or(str::is_empty) {
            return Err(ServeError::Config(format!(
                "{} is reachable from other machines: give a token (--token-env NAME) or bind to 127.0.0.1",
                opts.host
            )));
        }
        let listener = TcpListener::bind(addrs.as_slice())
            .map_err(|e| ServeError::Io { what: format!("binding {}:{}", opts.host, opts.port), source: e })?;
        listener.set_nonblocking(true).map_err(|e| ServeError::Io { what: "listener".into(), source: e })?;
        let common = Common {
            shared,
            opts,
            sessions: Mutex::new(HashMap::new()),
            stop: Arc::new(AtomicBool::new(false)),
            counter: AtomicU64::new(0),
            consoles: AtomicUsize::new(0),
        };
        Ok(Self { listener, common: Arc::new(common) })
    }

    pub fn local_addr(&self) -> Result<SocketAddr, ServeError> {
        self.listener.local_addr().map_err(|e| ServeError::Io { what: "listener address".into(), source: e })
    }

    /// Setting this flag ends [`Server::run`]: sessions are closed with "going away".
    pub fn stopper(&self) -> Arc<AtomicBool> {
        self.common.stop.clone()
    }

    /// Serves until stopped; returns once every connection has ended.
    pub fn run(&self) {
        let mut workers: Vec<std::thread::JoinHandle<()>> = Vec::new();
        while !self.common.stop.load(Ordering::Relaxed) {
            match self.listener.accept() {
                Ok((stream, peer)) => {
                    let conn = Connection { common: self.common.clone(), peer };
                    match std::thread::Builder::new().name(format!("conn-{peer}")).spawn(move || conn.serve(stream)) {
                        Ok(h) => workers.push(h),
                        Err(e) => tracing::warn!(%peer, error = %e, "cannot start a connection thread"),
                    }
                    workers.retain(|h| !h.is_finished());
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(Duration::from_millis(5)),
                Err(e) => {
                    tracing::warn!(error = %e, "accept failed");
                    std::thread::sleep(Duration::from_millis(50));
                }
            }
        }
        for h in workers {
            let _ = h.join();
        }
        tracing::info!("server stopped");
    }
}

struct Connection {
    common: Arc<Common>,
    peer: SocketAddr,
}

/// The request head already read, then the socket: what the websocket handshake reads from.
struct Prefixed {
    head: Vec<u8>,
    pos: usize,
    inner: TcpStream,
}

impl Read for Prefixed {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pos < self.head.len() {
            let n = buf.len().min(self.head.len() - self.pos);
            buf[..n].copy_from_slice(&self.head[self.pos..self.pos + n]);
            self.pos += n;
            return Ok(n);
        }
        self.inner.read(buf)
    }
}

impl Write for Prefixed {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// A parsed HTTP request head.
struct Head {
    method: String,
    path: String,
    headers: Vec<(String, String)>,
    /// Bytes of the head (the body, if any, follows in `buf`).
    len: usize,
    buf: Vec<u8>,
}

impl Head {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

fn response(stream: &mut TcpStream, status: &str, content_type: &str, body: &[u8]) {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = stream.write_all(head.as_bytes()).and_then(|_| stream.write_all(body)).and_then(|_| stream.flush());
}

fn json_response(stream: &mut TcpStream, status: &str, v: &serde_json::Value) {
    response(stream, status, "application/json", v.to_string().as_bytes());
}

/// Equal tokens, compared in time independent of where they differ.
fn same_secret(a: &str, b: &str) -> bool {
    let (ha, hb) = (sha2::Sha256::digest(a.as_bytes()), sha2::Sha256::digest(b.as_bytes()));
    ha.iter().zip(hb.iter()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

impl Connection {
    /// openpi's `Authorization: Api-Key TOKEN`, or `?token=TOKEN` in the path (a browser cannot
    /// set headers on a websocket, so the console passes its page's query on).
    fn authorised(&self, head: &Head) -> bool {
        match &self.common.opts.token {
            None => true,
            Some(token) => {
                let header = head.header("authorization").and_then(|v| v.strip_prefix("Api-Key ")).map(str::trim);
                let query =
                    head.path.split_once('?').and_then(|(_, q)| q.split('&').find_map(|kv| kv.strip_prefix("token=")));
                header.or(query).is_some_and(|given| same_secret(given, token))
            }
        }
    }

    fn read_head(&self, stream: &mut TcpStream) -> Result<Head, String> {
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut buf = Vec::with_capacity(1024);
        let mut chunk = [0u8; 4096];
        loop {
            if Instant::now() > deadline || self.common.stop.load(Ordering::Relaxed) {
                return Err("no complete request head within 10 s".into());
            }
            match stream.read(&mut chunk) {
                Ok(0) => return Err("closed before a request".into()),
                Ok(n) => buf.extend_from_slice(&chunk[..n]),
                Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => continue,
                Err(e) => return Err(e.to_string()),
            }
            let mut headers = [httparse::EMPTY_HEADER; 64];
            let mut req = httparse::Request::new(&mut headers);
            match req.parse(&buf) {
                Ok(httparse::Status::Complete(len)) => {
                    return Ok(Head {
                        method: req.method.unwrap_or("").to_string(),
                        path: req.path.unwrap_or("").to_string(),
                        headers: req
                            .headers
                            .iter()
                            .map(|h| (h.name.to_string(), String::from_utf8_lossy(h.value).into_owned()))
                            .collect(),
                        len,
                        buf,
                    })
                }
                Ok(httparse::Status::Partial) if buf.len() <= MAX_HEAD => continue,
                Ok(httparse::Status::Partial) => return Err(format!("request head over {MAX_HEAD} bytes")),
                Err(e) => return Err(format!("not an HTTP request: {e}")),
            }
        }
    }

    fn serve(self, mut stream: TcpStream) {
        let _ = stream.set_nodelay(true);
        let _ = stream.set_nonblocking(false);
        let _ = stream.set_read_timeout(Some(POLL));
        let head = match self.read_head(&mut stream) {
            Ok(h) => h,
            Err(e) => {
                tracing::info!(peer = %self.peer, error = %e, "connection dropped");
                if e.starts_with("not an HTTP") || e.contains("over") {
                    response(&mut stream, "400 Bad Request", "text/plain", e.as_bytes());
                }
                return;
            }
        };
        let path = head.path.split('?').next().unwrap_or("").to_string();
        let upgrade = head.header("upgrade").is_some_and(|u| u.eq_ignore_ascii_case("websocket"));
        match (head.method.as_str(), path.as_str(), upgrade) {
            ("GET", "/healthz", false) => response(&mut stream, "200 OK", "text/plain", b"OK"),
            // The console's static files hold nothing secret; its websocket needs the token.
            ("GET", "/", false) if self.common.opts.ui => {
                response(&mut stream, "200 OK", "text/html; charset=utf-8", crate::console::INDEX_HTML.as_bytes())
            }
            ("GET", "/console.js", false) if self.common.opts.ui => {
                response(&mut stream, "200 OK", "text/javascript; charset=utf-8", crate::console::CONSOLE_JS.as_bytes())
            }
            (_, _, _) if !self.authorised(&head) => {
                tracing::warn!(peer = %self.peer, path, "refused: no valid Api-Key");
                response(&mut stream, "401 Unauthorized", "text/plain", b"an Authorization: Api-Key header is needed");
            }
            ("GET", "/metadata", false) => json_response(&mut stream, "200 OK", &self.common.shared.metadata(None)),
            ("GET", "/console", true) if self.common.opts.ui => self.console(stream, head),
            ("POST", "/style", false) => self.post_style(&mut stream, &head),
            ("GET", _, true) => self.websocket(stream, head),
            _ => response(
                &mut stream,
                "404 Not Found",
                "text/plain",
                b"GET /healthz, GET /metadata, POST /style, a websocket upgrade, or GET / with --ui",
            ),
        }
    }

    /// `POST /style` with `{"session": ID, "prompt": TEXT}` or `{"session": ID, "z": [Z]}`: changes a
    /// running session's style from outside (a voice or UI front end); it applies from the
    /// session's next step.
    fn post_style(&self, stream: &mut TcpStream, head: &Head) {
        let length: usize = head.header("content-length").and_then(|l| l.trim().parse().ok()).unwrap_or(0);
        if length > MAX_BODY {
            return response(stream, "413 Payload Too Large", "text/plain", b"at most 64 KiB");
        }
        let mut body = head.buf[head.len..].to_vec();
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut chunk = [0u8; 4096];
        while body.len() < length && Instant::now() < deadline {
            match stream.read(&mut chunk) {
                Ok(0) => break,
                Ok(n) => body.extend_from_slice(&chunk[..n]),
                Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                Err(_) => break,
            }
        }
        body.truncate(length);
        let bad = |stream: &mut TcpStream, m: String| {
            json_response(stream, "400 Bad Request", &serde_json::json!({ "error": m }));
        };
        let v: serde_json::Value = match serde_json::from_slice(&body) {
            Ok(v) => v,
            Err(e) => return bad(stream, format!("the body must be JSON: {e}")),
        };
        let Some(id) = v.get("session").and_then(|s| s.as_str()) else {
            return bad(stream, "no \"session\" (the id sent in the metadata frame)".into());
        };
        let session = self.common.sessions.lock().ok().and_then(|s| s.get(id).cloned());
        let Some(session) = session else {
            return json_response(stream, "404 Not Found", &serde_json::json!({ "error": format!("no session {id}") }));
        };
        let Ok(mut s) = session.lock() else {
            return json_response(stream, "500 Internal Server Error", &serde_json::json!({ "error": "session lost" }));
        };
        let result = match (v.get("prompt").and_then(|p| p.as_str()), v.get("z")) {
            (Some(p), None) if p.chars().count() <= crate::session::MAX_PROMPT_CHARS => s.prompt(p).map(Some),
            (None, Some(z)) => match z
                .as_array()
                .map(|a| a.iter().map(|x| x.as_f64()).collect::<Option<Vec<_>>>())
                .unwrap_or_else(|| z.as_f64().map(|x| vec![x]))
            {
                Some(z) => s.set_z(z).map(|_| None),
                None => Err("z must be a number or a list of numbers".into()),
            },
            _ => Err("give either \"prompt\" (a string) or \"z\"".into()),
        };
        match result {
            Ok(decision) => {
                tracing::info!(session = id, "style set over HTTP");
                json_response(
                    stream,
                    "200 OK",
                    &serde_json::json!({"session": id, "z": s.z(), "decision": decision, "applies_from_step": s.steps()}),
                );
            }
            Err(e) => bad(stream, e),
        }
    }

    /// The websocket handshake on the already-read head, with this server's message limits.
    fn accept(&self, stream: TcpStream, head: Head) -> Result<tungstenite::WebSocket<Prefixed>, String> {
        let config = WebSocketConfig::default()
            .max_message_size(Some(self.common.opts.max_frame_bytes))
            .max_frame_size(Some(self.common.opts.max_frame_bytes));
        let prefixed = Prefixed { head: head.buf, pos: 0, inner: stream };
        tungstenite::accept_with_config(prefixed, Some(config)).map_err(|e| format!("websocket handshake failed: {e}"))
    }

    fn console(self, mut stream: TcpStream, head: Head) {
        // Each console page runs a simulator of its own: a few at a time.
        if self.common.consoles.fetch_add(1, Ordering::SeqCst) >= MAX_CONSOLES {
            self.common.consoles.fetch_sub(1, Ordering::SeqCst);
            tracing::warn!(peer = %self.peer, "refused: {MAX_CONSOLES} console pages open already");
            return response(&mut stream, "503 Service Unavailable", "text/plain", b"too many console pages");
        }
        let started = Instant::now();
        let (prompts, errors, why) = match self.accept(stream, head) {
            Ok(mut ws) => {
                tracing::info!(peer = %self.peer, "console opened");
                crate::console::run(&mut ws, &self.common.shared, &self.common.stop)
            }
            Err(e) => (0, 1, e),
        };
        self.common.consoles.fetch_sub(1, Ordering::SeqCst);
        tracing::info!(peer = %self.peer, prompts, errors, seconds = started.elapsed().as_secs_f64(), end = %why, "console closed");
    }

    fn new_id(&self) -> String {
        let n = self.common.counter.fetch_add(1, Ordering::Relaxed);
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
        let h = sha2::Sha256::digest(format!("{n}:{now}:{}:{}", self.peer, std::process::id()).as_bytes());
        h.iter().take(8).map(|b| format!("{b:02x}")).collect()
    }

    fn websocket(self, mut stream: TcpStream, head: Head) {
        let id = self.new_id();
        let session = Arc::new(Mutex::new(Session::new(id.clone(), self.common.shared.clone())));
        {
            let Ok(mut all) = self.common.sessions.lock() else { return };
            if all.len() >= self.common.opts.max_sessions {
                drop(all);
                tracing::warn!(peer = %self.peer, "refused: {} sessions already", self.common.opts.max_sessions);
                return response(&mut stream, "503 Service Unavailable", "text/plain", b"too many sessions");
            }
            all.insert(id.clone(), session.clone());
        }
        let started = Instant::now();
        let (requests, errors, why) = match self.accept(stream, head) {
            Ok(mut ws) => {
                tracing::info!(session = %id, peer = %self.peer, "session opened");
                self.session_loop(&mut ws, &session)
            }
            Err(e) => (0, 1, e),
        };
        if let Ok(mut all) = self.common.sessions.lock() {
            all.remove(&id);
        }
        tracing::info!(
            session = %id,
            peer = %self.peer,
            requests,
            errors,
            seconds = started.elapsed().as_secs_f64(),
            end = %why,
            "session closed"
        );
    }

    /// Returns (requests, errors, why it ended).
    fn session_loop(&self, ws: &mut tungstenite::WebSocket<Prefixed>, session: &Mutex<Session>) -> (u64, u64, String) {
        let (mut requests, mut errors) = (0u64, 0u64);
        let id = session.lock().map(|s| s.id.clone()).unwrap_or_default();
        let metadata = wire::encode(&wire::from_json(&self.common.shared.metadata(Some(&id))));
        if let Err(e) = ws.send(Message::binary(metadata)) {
            return (0, 1, format!("sending the metadata: {e}"));
        }
        // Token bucket: one second's worth of requests may come at once.
        let rate = self.common.opts.max_rate_hz;
        let (mut tokens, mut refilled) = (rate, Instant::now());
        let close = |ws: &mut tungstenite::WebSocket<Prefixed>, code: CloseCode, reason: &str| {
            let _ = ws.close(Some(CloseFrame { code, reason: reason.to_string().into() }));
            let _ = ws.flush();
        };
        loop {
            if self.common.stop.load(Ordering::Relaxed) {
                close(ws, CloseCode::Away, "server shutting down");
                return (requests, errors, "server shutdown".into());
            }
            let msg = match ws.read() {
                Ok(m) => m,
                Err(tungstenite::Error::Io(e))
                    if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) =>
                {
                    continue
                }
                Err(tungstenite::Error::Capacity(e)) => {
                    tracing::warn!(session = %id, peer = %self.peer, error = %e, "frame too large");
                    close(ws, CloseCode::Size, "frame too large");
                    return (requests, errors + 1, format!("frame too large: {e}"));
                }
                Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => {
                    return (requests, errors, "client closed".into())
                }
                Err(tungstenite::Error::Protocol(tungstenite::error::ProtocolError::ResetWithoutClosingHandshake)) => {
                    return (requests, errors, "client went away without closing".into())
                }
                Err(e) => return (requests, errors + 1, format!("connection error: {e}")),
            };
            let bytes = match msg {
                Message::Binary(b) => b,
                Message::Text(_) => {
                    errors += 1;
                    let m = "error: a text frame is not a request; send binary msgpack (openpi's encoding)";
                    tracing::warn!(session = %id, peer = %self.peer, "text frame");
                    if ws.send(Message::text(m)).is_err() {
                        return (requests, errors, "closed while answering".into());
                    }
                    continue;
                }
                Message::Close(_) => return (requests, errors, "client closed".into()),
                _ => continue,
            };
            requests += 1;
            let now = Instant::now();
            tokens = (tokens + now.duration_since(refilled).as_secs_f64() * rate).min(rate);
            refilled = now;
            let answer = if tokens < 1.0 {
                Err(format!("rate limit: at most {rate} requests per second per session"))
            } else {
                tokens -= 1.0;
                match session.lock() {
                    Ok(mut s) => wire::decode(&bytes)
                        .and_then(|v| Request::parse(&v, &self.common.shared))
                        .map_err(|e| e.0)
                        .and_then(|r| s.handle(r)),
                    Err(_) => Err("the session was lost to an earlier failure".into()),
                }
            };
            let sent = match answer {
                Ok(v) => ws.send(Message::binary(wire::encode(&v))),
                Err(e) => {
                    errors += 1;
                    tracing::warn!(session = %id, peer = %self.peer, error = %e, "request refused");
                    ws.send(Message::text(format!("error: {e}")))
                }
            };
            if sent.is_err() {
                return (requests, errors, "closed while answering".into());
            }
        }
    }
}
