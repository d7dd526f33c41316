// Starts `relay lsp` for .relay files.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("relay").get("path") || "relay";
  client = new LanguageClient(
    "relay",
    "relay",
    { command, args: ["lsp"] },
    { documentSelector: [{ scheme: "file", language: "relay" }] }
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
