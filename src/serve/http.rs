//! The routes of `hrc serve`, the bearer token and the body limit.
//!
//! Handlers only parse and answer: each hands its run to a blocking thread (the policy's
//! re-plan and the fsync both block), where [`super::site`] does the work. Bodies are parsed
//! here rather than by axum's extractor so every refusal is JSON naming what was expected.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, Request, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::json;

use super::site::{Answer, Event};
use super::{NewRun, Service};

/// The service's routes over `service`, bodies at most `max_body` bytes.
pub(super) fn router(service: Arc<Service>, max_body: usize) -> Router {
    Router::new()
        .route("/runs", get(list).post(create))
        .route("/runs/{id}", get(state))
        .route("/runs/{id}/events", axum::routing::post(event))
        .route("/runs/{id}/next", get(next))
        .route("/runs/{id}/gantt.svg", get(gantt))
        .route_layer(middleware::from_fn_with_state(service.clone(), auth))
        .route("/health", get(|| async { Json(json!({"ok": true})) }))
        .layer(DefaultBodyLimit::max(max_body))
        .with_state(service)
}

/// Refuses a request without the service's bearer token (none needed with
/// `--insecure-local`).
async fn auth(
    State(s): State<Arc<Service>>,
    headers: HeaderMap,
    req: Request,
    next: Next,
) -> Response {
    if let Some(token) = &s.token {
        let given = headers
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .map(str::as_bytes);
        if !given.is_some_and(|g| same(g, token)) {
            let body =
                json!({"error": "send the service's token as `Authorization: Bearer <token>`"});
            return (
                StatusCode::UNAUTHORIZED,
                [(header::WWW_AUTHENTICATE, "Bearer")],
                Json(body),
            )
                .into_response();
        }
    }
    next.run(req).await
}

/// Compares in time that does not depend on where the two differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

fn answer((status, body): Answer) -> Response {
    let status = StatusCode::from_u16(status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    (status, Json(body)).into_response()
}

fn error(status: u16, msg: impl std::fmt::Display) -> Response {
    answer((status, json!({"error": msg.to_string()})))
}

/// A JSON body as `T`, or a 422 naming what was expected.
fn parse<T: serde::de::DeserializeOwned>(body: &Bytes, what: &str) -> Result<T, Response> {
    serde_json::from_slice(body).map_err(|e| error(422, format!("expected {what}: {e}")))
}

/// Runs `f` on a blocking thread.
async fn blocking(f: impl FnOnce() -> Response + Send + 'static) -> Response {
    tokio::task::spawn_blocking(f)
        .await
        .unwrap_or_else(|e| error(500, format!("the request's thread failed: {e}")))
}

async fn list(State(s): State<Arc<Service>>) -> Response {
    blocking(move || Json(json!({"runs": s.list()})).into_response()).await
}

async fn create(State(s): State<Arc<Service>>, body: Bytes) -> Response {
    let req: NewRun = match parse(&body, "a run: {\"schedule\": \"latest\" or an id, \"policy\"?, \"judge_draws\"?, \"seed\"?, \"stream\"?, \"workers\"?}") {
        Ok(r) => r,
        Err(r) => return r,
    };
    blocking(move || match s.create(req) {
        Ok(header) => answer((201, json!(header))),
        Err(e) => error(422, format!("{e:#}")),
    })
    .await
}

/// The run `id`, or a 404.
fn find(s: &Service, id: &str) -> Result<Arc<std::sync::Mutex<super::site::SiteRun>>, Response> {
    s.run(id).ok_or_else(|| {
        let id: String = id.chars().take(40).collect();
        error(404, format!("no run `{id}`; GET /runs lists them"))
    })
}

async fn state(State(s): State<Arc<Service>>, Path(id): Path<String>) -> Response {
    blocking(move || match find(&s, &id) {
        Ok(run) => answer(run.lock().unwrap_or_else(|e| e.into_inner()).state()),
        Err(r) => r,
    })
    .await
}

async fn event(State(s): State<Arc<Service>>, Path(id): Path<String>, body: Bytes) -> Response {
    let e: Event = match parse(&body, "an event: {\"event_id\", \"t\", \"kind\": started|finished|executor_unavailable|executor_available, \"task\"?, \"executor\"?, \"until\"?}") {
        Ok(e) => e,
        Err(r) => return r,
    };
    blocking(move || match find(&s, &id) {
        Ok(run) => answer(run.lock().unwrap_or_else(|e| e.into_inner()).post(e)),
        Err(r) => r,
    })
    .await
}

async fn next(State(s): State<Arc<Service>>, Path(id): Path<String>) -> Response {
    blocking(move || match find(&s, &id) {
        Ok(run) => answer(
            run.lock()
                .unwrap_or_else(|e| e.into_inner())
                .next(&s.device),
        ),
        Err(r) => r,
    })
    .await
}

async fn gantt(State(s): State<Arc<Service>>, Path(id): Path<String>) -> Response {
    blocking(move || match find(&s, &id) {
        Ok(run) => match run.lock().unwrap_or_else(|e| e.into_inner()).gantt() {
            Ok(svg) => ([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response(),
            Err(e) => error(500, format!("{e:#}")),
        },
        Err(r) => r,
    })
    .await
}
