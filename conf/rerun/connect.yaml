# Rerun recording mode: off | save | spawn | connect | serve (see README, "Recordings").
mode: "connect"
every: 1                 # log every k-th generation
max_paths: 50            # at most this many population paths per logged generation
archive_points: 500      # at most this many archived behaviours drawn
address: null            # connect: host:port of a running viewer (default: the local viewer)
web_port: 9090           # serve: the web viewer's port (bound to localhost)
grpc_port: 9876
bind: 127.0.0.1          # serve: the address the servers listen on
