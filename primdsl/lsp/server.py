"""The language server: pygls over stdio, answering from `primdsl.lsp.features.Analysis`.

Every open `.prim` file is loaded and checked on open and on every change (the whole
text, as `primdsl check` does: the check takes ~30 ms on the towel task) and its
diagnostics are published with the codes, messages and ranges of `check`; a
diagnostic's notes become its related information. Every request is answered from the
latest `Analysis` of its file. A handler that fails logs the error to the client
(`window/logMessage`) and answers nothing: no input stops the server.
"""
from __future__ import annotations

import functools
import traceback
from bisect import bisect_right

from lsprotocol import types as T
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from .. import __version__
from ..diagnostics import Severity
from .features import Analysis, Location

TOKEN_TYPES = ["keyword", "comment", "string", "number", "type", "function", "variable", "parameter", "enumMember",
               "class", "method", "event", "property", "namespace"]
TOKEN_MODIFIERS = ["declaration", "readonly", "defaultLibrary"]
LEGEND = T.SemanticTokensLegend(token_types=TOKEN_TYPES, token_modifiers=TOKEN_MODIFIERS)

_COMPLETION_KINDS = {
    "keyword": T.CompletionItemKind.Keyword, "primitive": T.CompletionItemKind.Function,
    "finger": T.CompletionItemKind.Variable, "face": T.CompletionItemKind.EnumMember,
    "param": T.CompletionItemKind.Constant, "state": T.CompletionItemKind.Class, "step": T.CompletionItemKind.Method,
    "failure": T.CompletionItemKind.Event, "setting": T.CompletionItemKind.Property, "unit": T.CompletionItemKind.Unit,
    "function": T.CompletionItemKind.Function, "value": T.CompletionItemKind.Variable,
    "property": T.CompletionItemKind.Property,
}
_SYMBOL_KINDS = {
    "state": T.SymbolKind.Class, "transition": T.SymbolKind.Event, "step": T.SymbolKind.Method,
    "param": T.SymbolKind.Constant, "failure": T.SymbolKind.EnumMember, "finger": T.SymbolKind.Variable,
    "face": T.SymbolKind.Field, "primitive": T.SymbolKind.Function,
}
_SEVERITY = {Severity.ERROR: T.DiagnosticSeverity.Error, Severity.WARNING: T.DiagnosticSeverity.Warning,
             Severity.NOTE: T.DiagnosticSeverity.Information}


class PrimServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("primdsl", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Incremental)
        self.files: dict[str, Analysis] = {}
        self._line_cache: dict[str, tuple[list[str], list[int]]] = {}

    # ------------------------------------------------------------------ positions
    def _lines(self, text: str) -> tuple[list[str], list[int]]:
        """The lines of a text and the offset each begins at (kept for the last few texts)."""
        got = self._line_cache.get(text)
        if got is None:
            lines = text.split("\n")
            starts = [0]
            for ln in lines[:-1]:
                starts.append(starts[-1] + len(ln) + 1)
            got = self._line_cache[text] = (lines, starts)
            if len(self._line_cache) > 8:
                self._line_cache.pop(next(iter(self._line_cache)))
        return got

    def units(self, s: str) -> int:
        return self.workspace.position_codec.client_num_units(s)

    def pos(self, text: str, line: int, col: int) -> T.Position:
        """A (line, code point) position as the client counts (UTF-16 unless it chose otherwise)."""
        lines, _ = self._lines(text)
        if line >= len(lines):
            return T.Position(line=len(lines) - 1, character=self.units(lines[-1]))
        return T.Position(line=line, character=self.units(lines[line][:col]))

    def offset_range(self, text: str, start: int, end: int) -> T.Range:
        _, starts = self._lines(text)
        l0 = bisect_right(starts, start) - 1
        l1 = bisect_right(starts, end) - 1
        return T.Range(start=self.pos(text, l0, start - starts[l0]), end=self.pos(text, l1, end - starts[l1]))

    def line_range(self, text: str | None, r) -> T.Range:
        if text is None:  # another file's text is not at hand: columns as code points
            return T.Range(start=T.Position(line=max(r.line, 0), character=max(r.col, 0)),
                           end=T.Position(line=max(r.end_line, 0), character=max(r.end_col, 0)))
        return T.Range(start=self.pos(text, max(r.line, 0), max(r.col, 0)),
                       end=self.pos(text, max(r.end_line, 0), max(r.end_col, 0)))

    def offset(self, a: Analysis, position: T.Position) -> int:
        """A client position as a character offset of the text."""
        lines, starts = self._lines(a.text)
        if position.line >= len(lines):
            return len(a.text)
        col = 0
        units = 0
        for ch in lines[position.line]:
            if units >= position.character:
                break
            units += self.units(ch)
            col += 1
        return starts[position.line] + col

    # ------------------------------------------------------------------ files
    def analyse(self, uri: str) -> Analysis:
        doc = self.workspace.get_text_document(uri)
        text = doc.source
        old = self.files.get(uri)
        if old is not None and old.text == text:
            return old
        path = to_fs_path(uri) or uri
        a = Analysis(text, path, previous=old)
        self.files[uri] = a
        return a

    def publish(self, uri: str, version: int | None = None) -> None:
        a = self.analyse(uri)
        out = []
        for d, rng, notes in a.diagnostics():
            related = []
            for nr, msg in notes:
                text = a.text if nr.path == a.path else _text_of(a, nr.path)
                related.append(T.DiagnosticRelatedInformation(
                    location=T.Location(uri=_uri_of(a, nr.path, uri), range=self.line_range(text, nr)), message=msg))
            if d.help:  # the message stays check's; the help shows under it
                related.append(T.DiagnosticRelatedInformation(
                    location=T.Location(uri=uri, range=self.line_range(a.text, rng)), message=f"help: {d.help}"))
            out.append(T.Diagnostic(range=self.line_range(a.text, rng), message=d.message, severity=_SEVERITY[d.severity],
                                    code=d.code, source="primdsl", related_information=related or None))
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=out, version=version))

    def location(self, loc: Location, uri: str, a: Analysis) -> T.Location:
        target = uri if loc.path == a.path else _file_uri(loc.path)
        return T.Location(uri=target, range=self.offset_range(loc.text, loc.start, loc.end))


def _file_uri(path: str) -> str:
    from pathlib import Path

    try:
        return Path(path).resolve().as_uri()
    except ValueError:
        return path


def _uri_of(a: Analysis, path: str, uri: str) -> str:
    from .features import real_path

    return uri if path == a.path else _file_uri(real_path(path))


def _text_of(a: Analysis, path: str) -> str | None:
    src = a.doc.sources.get(path)
    return src.text if src is not None else None


class RefusedRequest(JsonRpcInvalidParams):
    """A request the server answers with an error on purpose (a rename to a taken name)."""


def _guard(default=None):
    """A handler that fails logs why and answers `default`: the server goes on."""

    def wrap(fn):
        @functools.wraps(fn)
        def inner(ls: PrimServer, params):
            try:
                return fn(ls, params)
            except RefusedRequest:
                raise
            except Exception as exc:  # noqa: BLE001 - a bug must not stop the server
                ls.window_log_message(T.LogMessageParams(
                    type=T.MessageType.Error,
                    message=f"primdsl lsp: internal error in {fn.__name__}: {type(exc).__name__}: {exc}\n"
                            + traceback.format_exc()))
                return default

        return inner

    return wrap


def build_server() -> PrimServer:
    ls = PrimServer()

    @ls.feature(T.TEXT_DOCUMENT_DID_OPEN)
    @_guard()
    def did_open(ls: PrimServer, params: T.DidOpenTextDocumentParams):
        ls.publish(params.text_document.uri, params.text_document.version)

    @ls.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    @_guard()
    def did_change(ls: PrimServer, params: T.DidChangeTextDocumentParams):
        ls.publish(params.text_document.uri, params.text_document.version)

    @ls.feature(T.TEXT_DOCUMENT_DID_SAVE)
    @_guard()
    def did_save(ls: PrimServer, params: T.DidSaveTextDocumentParams):
        # an imported file may have changed on disk: check again
        ls.files.pop(params.text_document.uri, None)
        ls.publish(params.text_document.uri)

    @ls.feature(T.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    @_guard()
    def watched_files_changed(ls: PrimServer, params: T.DidChangeWatchedFilesParams):
        # a library an open file imports may have changed: check every open file again
        for uri in list(ls.files):
            ls.files.pop(uri, None)
            ls.publish(uri)

    @ls.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    @_guard()
    def did_close(ls: PrimServer, params: T.DidCloseTextDocumentParams):
        ls.files.pop(params.text_document.uri, None)
        ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[]))

    @ls.feature(T.TEXT_DOCUMENT_HOVER)
    @_guard()
    def hover(ls: PrimServer, params: T.HoverParams):
        a = ls.analyse(params.text_document.uri)
        got = a.hover(ls.offset(a, params.position))
        if got is None:
            return None
        md, s, e = got
        return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=md), range=ls.offset_range(a.text, s, e))

    @ls.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=[".", " ", "("]))
    @_guard()
    def completion(ls: PrimServer, params: T.CompletionParams):
        a = ls.analyse(params.text_document.uri)
        items = []
        for c in a.completions(ls.offset(a, params.position)):
            snippet = c.insert is not None and "$" in c.insert
            items.append(T.CompletionItem(
                label=c.label, kind=_COMPLETION_KINDS.get(c.kind), detail=c.detail or None,
                documentation=T.MarkupContent(kind=T.MarkupKind.Markdown, value=c.doc) if c.doc else None,
                insert_text=c.insert, sort_text=c.sort or None,
                insert_text_format=T.InsertTextFormat.Snippet if snippet else None))
        return T.CompletionList(is_incomplete=False, items=items)

    @ls.feature(T.TEXT_DOCUMENT_DEFINITION)
    @_guard()
    def definition(ls: PrimServer, params: T.DefinitionParams):
        a = ls.analyse(params.text_document.uri)
        locs = a.definition(ls.offset(a, params.position))
        return [ls.location(x, params.text_document.uri, a) for x in locs] or None

    @ls.feature(T.TEXT_DOCUMENT_REFERENCES)
    @_guard()
    def references(ls: PrimServer, params: T.ReferenceParams):
        a = ls.analyse(params.text_document.uri)
        include = params.context.include_declaration if params.context is not None else True
        locs = a.references(ls.offset(a, params.position), include)
        return [ls.location(x, params.text_document.uri, a) for x in locs] or None

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    @_guard()
    def highlight(ls: PrimServer, params: T.DocumentHighlightParams):
        a = ls.analyse(params.text_document.uri)
        return [T.DocumentHighlight(range=ls.offset_range(a.text, s, e),
                                    kind=T.DocumentHighlightKind.Write if is_def else T.DocumentHighlightKind.Read)
                for s, e, is_def in a.highlights(ls.offset(a, params.position))] or None

    @ls.feature(T.TEXT_DOCUMENT_FOLDING_RANGE)
    @_guard()
    def folding(ls: PrimServer, params: T.FoldingRangeParams):
        a = ls.analyse(params.text_document.uri)
        kinds = {"region": T.FoldingRangeKind.Region, "comment": T.FoldingRangeKind.Comment}
        return [T.FoldingRange(start_line=s, end_line=e, kind=kinds[k]) for s, e, k in a.folding_ranges()]

    @ls.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
    @_guard()
    def prepare_rename(ls: PrimServer, params: T.PrepareRenameParams):
        a = ls.analyse(params.text_document.uri)
        got = a.prepare_rename(ls.offset(a, params.position))
        if isinstance(got, str):
            return None
        return ls.offset_range(a.text, *got)

    @ls.feature(T.TEXT_DOCUMENT_RENAME)
    @_guard()
    def rename(ls: PrimServer, params: T.RenameParams):
        a = ls.analyse(params.text_document.uri)
        got = a.rename(ls.offset(a, params.position), params.new_name)
        if isinstance(got, str):
            raise RefusedRequest(got)  # an error answer: the client shows why
        edits = [T.TextEdit(range=ls.offset_range(a.text, e.start, e.end), new_text=e.new_text) for e in got]
        return T.WorkspaceEdit(changes={params.text_document.uri: edits})

    @ls.feature(T.TEXT_DOCUMENT_FORMATTING)
    @_guard()
    def formatting(ls: PrimServer, params: T.DocumentFormattingParams):
        a = ls.analyse(params.text_document.uri)
        out, why = a.formatted()
        if out is None:
            ls.window_show_message(T.ShowMessageParams(type=T.MessageType.Warning, message=f"not formatted: {why}"))
            return None
        if out == a.text:
            return []
        return [T.TextEdit(range=ls.offset_range(a.text, 0, len(a.text)), new_text=out)]

    @ls.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    @_guard()
    def document_symbol(ls: PrimServer, params: T.DocumentSymbolParams):
        a = ls.analyse(params.text_document.uri)

        def conv(d):
            return T.DocumentSymbol(name=d.name, kind=_SYMBOL_KINDS[d.kind], detail=d.detail or None,
                                    range=ls.offset_range(a.text, d.start, d.end),
                                    selection_range=ls.offset_range(a.text, d.sel_start, d.sel_end),
                                    children=[conv(c) for c in d.children] or None)

        return [conv(d) for d in a.symbols()]

    @ls.feature(T.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, LEGEND)
    @_guard()
    def semantic_tokens(ls: PrimServer, params: T.SemanticTokensParams):
        a = ls.analyse(params.text_document.uri)
        data: list[int] = []
        pl = pc = 0
        text = a.text
        for s, e, typ, mods in a.semantic_tokens():
            if "\n" in text[s:e]:
                continue  # tokens span one line
            r = ls.offset_range(text, s, e)
            line, col = r.start.line, r.start.character
            data += [line - pl, col - pc if line == pl else col, r.end.character - col, TOKEN_TYPES.index(typ),
                     sum(1 << TOKEN_MODIFIERS.index(m) for m in mods)]
            pl, pc = line, col
        return T.SemanticTokens(data=data)

    @ls.feature(T.TEXT_DOCUMENT_CODE_ACTION, T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]))
    @_guard()
    def code_action(ls: PrimServer, params: T.CodeActionParams):
        a = ls.analyse(params.text_document.uri)
        s = ls.offset(a, params.range.start)
        e = ls.offset(a, params.range.end)
        out = []
        for act in a.code_actions(s, e):
            d = act.diagnostic
            rng = ls.offset_range(a.text, *_diag_offsets(a, d))
            edits = [T.TextEdit(range=ls.offset_range(a.text, x.start, x.end), new_text=x.new_text) for x in act.edits]
            out.append(T.CodeAction(
                title=act.title, kind=T.CodeActionKind.QuickFix, is_preferred=True,
                diagnostics=[T.Diagnostic(range=rng, message=d.message, code=d.code, source="primdsl",
                                          severity=_SEVERITY[d.severity])],
                edit=T.WorkspaceEdit(changes={params.text_document.uri: edits})))
        return out

    return ls


def _diag_offsets(a: Analysis, d) -> tuple[int, int]:
    sp = d.span
    return a.index.offset(sp.line - 1, sp.col - 1), a.index.offset(sp.end_line - 1, sp.end_col - 1)


def serve() -> None:
    """Serve on stdin/stdout until the client says exit."""
    build_server().start_io()
