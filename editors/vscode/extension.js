// The primdsl extension: the TextMate grammar and language configuration are declared in
// package.json; this starts `primdsl lsp` (the language server, over stdio) for .prim files.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("primdsl");
  const folder = vscode.workspace.workspaceFolders && vscode.workspace.workspaceFolders[0];
  const expand = (s) => (folder ? s.replace("${workspaceFolder}", folder.uri.fsPath) : s);
  const command = expand(config.get("server.command", "primdsl"));
  const args = config.get("server.args", ["lsp"]).map(expand);
  const serverOptions = {
    run: { command, args, transport: TransportKind.stdio },
    debug: { command, args, transport: TransportKind.stdio },
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "prim" }, { scheme: "untitled", language: "prim" }],
    synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/*.prim") },
  };
  client = new LanguageClient("primdsl", "primdsl", serverOptions, clientOptions);
  client.start().catch((err) => {
    vscode.window.showErrorMessage(
      `primdsl: could not start '${command} ${args.join(" ")}' (${err.message}). ` +
        "Install it with pip install 'primdsl[lsp]' or set primdsl.server.command.");
  });
  context.subscriptions.push({ dispose: () => client && client.stop() });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
