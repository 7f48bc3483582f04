// Mounts Foxglove Studio's App the way its web build does, with two things of our own:
// an in-memory layout storage holding the layout named by `layoutId` (1.48 cannot load a
// layout from a URL; the file is served from /layouts/<layoutId>.json), and an in-memory
// app configuration (no local storage state carried between runs).
/* global React, ReactDOM */
(async function boot() {
  const studio = self; // the bundle's exports land on the page's global object
  const params = new URLSearchParams(location.search);
  const layoutId = params.get("layoutId");

  const layouts = new Map();
  if (layoutId) {
    const response = await fetch(`/layouts/${encodeURIComponent(layoutId)}.json`);
    if (!response.ok) {
      throw new Error(`layout ${layoutId}: HTTP ${response.status}`);
    }
    const data = await response.json();
    layouts.set(layoutId, {
      id: layoutId,
      name: layoutId,
      permission: "CREATOR_WRITE",
      baseline: { data, savedAt: new Date(0).toISOString() },
      working: undefined,
      syncInfo: undefined,
    });
  }
  const layoutStorage = {
    async list() {
      return [...layouts.values()];
    },
    async get(_namespace, id) {
      return layouts.get(id);
    },
    async put(_namespace, layout) {
      layouts.set(layout.id, layout);
      return layout;
    },
    async delete(_namespace, id) {
      layouts.delete(id);
    },
    async importLayouts() {},
    async migrateUnnamespacedLayouts() {},
  };

  const settings = new Map([
    ["colorScheme", "light"],
    ["timezone", "UTC"],
    ["telemetry.telemetryEnabled", false],
    ["telemetry.crashReportingEnabled", false],
  ]);
  const listeners = new Map();
  const appConfiguration = {
    get: (key) => settings.get(key),
    async set(key, value) {
      settings.set(key, value);
      for (const cb of listeners.get(key) ?? []) cb(value);
    },
    addChangeListener(key, cb) {
      listeners.set(key, [...(listeners.get(key) ?? []), cb]);
    },
    removeChangeListener(key, cb) {
      listeners.set(key, (listeners.get(key) ?? []).filter((c) => c !== cb));
    },
  };

  await studio.initI18n();
  const app = React.createElement(studio.App, {
    deepLinks: [location.href],
    appConfiguration,
    dataSources: [new studio.RemoteDataSourceFactory()],
    layoutStorage,
    extensionLoaders: [],
    enableLaunchPreferenceScreen: false,
    enableGlobalCss: true,
  });
  ReactDOM.render(app, document.getElementById("root"));
  self.__trimMcapBooted = true;
})().catch((error) => {
  self.__trimMcapBootError = String(error?.stack ?? error);
  console.error("boot failed:", error);
});
