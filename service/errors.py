"""The contract's error JSON, ``{"error": {"code", "message", "details"?}}``, for every 4xx/5xx."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DataError
from starlette.exceptions import HTTPException as StarletteHTTPException

log = logging.getLogger(__name__)


class ApiError(Exception):
    """Raise anywhere in a request to answer ``status`` with the contract's error JSON."""

    def __init__(self, status: int, code: str, message: str, details: Any = None, headers: dict[str, str] | None = None):
        super().__init__(message)
        self.status = status
        self.code = code
        self.message = message
        self.details = details
        self.headers = headers


def not_found(what: str, ident: Any) -> ApiError:
    """404 for a missing object, worded the same whether it is missing or another club's."""
    return ApiError(404, f"{what}_not_found", f"No {what.replace('_', ' ')} with id {ident} in your club.")


def error_body(code: str, message: str, details: Any = None) -> dict:
    body: dict[str, Any] = {"code": code, "message": message}
    if details is not None:
        body["details"] = details
    return {"error": body}


def _location(loc: tuple) -> str:
    parts = [str(p) for p in loc if p not in ("body",)]
    return ".".join(parts) if parts else "body"


def _validation_message(errors: list[dict]) -> str:
    first = errors[0]
    where = _location(tuple(first.get("loc", ())))
    more = f" (and {len(errors) - 1} more problem(s), see details)" if len(errors) > 1 else ""
    return f"{where}: {first.get('msg', 'invalid value')}{more}."


_HTTP_CODES = {
    400: "bad_request",
    401: "unauthorized",
    403: "forbidden",
    404: "not_found",
    405: "method_not_allowed",
    406: "not_acceptable",
    409: "conflict",
    413: "payload_too_large",
    415: "unsupported_media_type",
}


def install_error_handlers(app: FastAPI) -> None:
    """Make every error the app can raise answer in the contract's shape."""

    @app.exception_handler(ApiError)
    async def _api_error(_request: Request, exc: ApiError):
        return JSONResponse(error_body(exc.code, exc.message, exc.details), status_code=exc.status, headers=exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _validation_error(_request: Request, exc: RequestValidationError):
        errors = [
            {"loc": list(e.get("loc", ())), "msg": e.get("msg", ""), "type": e.get("type", "")}
            for e in exc.errors()
        ]
        return JSONResponse(
            error_body("validation_error", _validation_message(errors), jsonable_encoder(errors)), status_code=422
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        code = _HTTP_CODES.get(exc.status_code, "http_error")
        if exc.status_code == 404:
            message = f"There is no {request.method} {request.url.path}; see /docs for the API."
        elif exc.status_code == 405:
            message = f"{request.method} is not allowed on {request.url.path}; see /docs for the methods it takes."
        else:
            message = str(exc.detail)
        return JSONResponse(error_body(code, message), status_code=exc.status_code, headers=getattr(exc, "headers", None))

    @app.exception_handler(OverflowError)
    @app.exception_handler(DataError)
    async def _unstorable_value(_request: Request, exc: Exception):
        """A value the database cannot hold (an id beyond 64 bits, a NUL in text): bad input, not our fault."""
        reason = str(getattr(exc, "orig", exc)).splitlines()[0][:200]
        return JSONResponse(
            error_body(
                "value_out_of_range",
                "A value in the request cannot be stored: a number is too large or a text holds a NUL character. Check ids and texts.",
                {"reason": reason},
            ),
            status_code=422,
        )

    @app.exception_handler(RecursionError)
    async def _too_deep(_request: Request, exc: RecursionError):
        """A body nested too deeply to parse (``[[[[…``): bad input, not our fault."""
        return JSONResponse(
            error_body("body_too_deep", "The request body is nested too deeply to read; send a flat document "
                       "(the formats in /docs nest a few levels at most)."),
            status_code=422,
        )

    @app.exception_handler(Exception)
    async def _unexpected(_request: Request, exc: Exception):
        log.exception("unhandled error", exc_info=exc)
        return JSONResponse(
            error_body("internal_error", "Something went wrong on our side; the request changed nothing. Try again."),
            status_code=500,
        )
