-- HAProxy Lua services of scripts/cluster.sh: answers for the connections the balancer cannot
-- place, in the protocol's own terms (JSON-RPC 2.0, one value per line), instead of a silent close.
--
-- uamp_queue_full: HAProxy's queue already holds --max-queue connections waiting for a server.
-- uamp_no_server:  no server is up (every health check failing).
-- Each request line of the connection is answered -32002 (busy) with its id, until the client
-- closes; a line that is not a request object gets id null.

local function request_id(line)
  -- The id as JSON text: a string (no escaped quotes inside, as uamp's clients send) or a number.
  local id = line:match('"id"%s*:%s*("[^"\\]*")') or line:match('"id"%s*:%s*(%-?[%d%.eE+%-]+)')
  return id or "null"
end

local function answer_busy(applet, message, data)
  while true do
    local line = applet:getline()
    if line == nil or line == "" then return end
    if line:match("%S") then
      applet:send('{"jsonrpc":"2.0","id":' .. request_id(line) .. ',"error":{"code":-32002,' ..
                  '"message":"' .. message .. '","data":' .. data .. '}}\n')
    end
  end
end

core.register_service("uamp_queue_full", "tcp", function(applet)
  local limit = os.getenv("UAMP_MAX_QUEUE") or "0"
  answer_busy(applet, "server busy: " .. limit .. " connections already wait in the balancer's " ..
              "queue for a free server; retry later", '{"balancer_queue":' .. limit .. '}')
end)

core.register_service("uamp_no_server", "tcp", function(applet)
  answer_busy(applet, "server busy: no uamp server is up behind the balancer; retry later",
              '{"servers_up":0}')
end)
