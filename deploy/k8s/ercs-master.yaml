# ERCS master on Kubernetes: one pod (StatefulSet, replicas 1) with the
# database on a ReadWriteOnce volume, and a Service on port 5555 that the
# workers (ercs-workers.yaml) connect to. See docs/cluster.md.
#
#   docker build -f deploy/k8s/Dockerfile -t ercs:0.1.0 .     # image with the binaries
#   mkdir -m 700 curve && ercs-master keygen --out curve/master && ercs-master keygen --out curve/worker
#   kubectl create secret generic ercs-curve-master --from-file=curve/master.key --from-file=curve/worker.pub
#   kubectl create secret generic ercs-curve-worker --from-file=curve/worker.key --from-file=curve/master.pub
#   kubectl create configmap ercs-sweep --from-file=sweep.toml=deploy/sweeps/demo.toml
#   kubectl apply -f deploy/k8s/ercs-master.yaml -f deploy/k8s/ercs-workers.yaml
#   kubectl logs -f ercs-master-0
#   kubectl exec ercs-master-0 -- ercs-query --db /var/lib/ercs/ercs.db experiments
#
# The volume must be a block or local volume (not NFS-backed): SQLite's WAL
# mode needs a local filesystem. A deleted or rescheduled pod gets the same
# volume back and resumes the sweep. When the sweep is finished the container
# stays up (idle) so that results can be queried; a pod that is stopped
# (SIGTERM) leaves the sweep resumable.
#
# The master binds every interface, which it allows only with CURVE: it
# admits the workers whose public key is in worker.pub and encrypts all
# traffic. The Secret ercs-curve-master (master.key, worker.pub) is mounted
# read-only with defaultMode 0400, but the kubelet adds group read for the
# pod's fsGroup (the files show as 0440), and ercs-master refuses a secret
# key readable by group or others (0400 or 0600 is required). So an init
# container copies the keys to a private in-memory folder, mode 0600, that
# only user 10001 can read.
apiVersion: v1
kind: Service
metadata:
  name: ercs-master
  labels:
    app.kubernetes.io/name: ercs
    app.kubernetes.io/component: master
spec:
  selector:
    app.kubernetes.io/name: ercs
    app.kubernetes.io/component: master
  ports:
    - name: zmq
      port: 5555
      targetPort: 5555
      protocol: TCP
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: ercs-master
  labels:
    app.kubernetes.io/name: ercs
    app.kubernetes.io/component: master
spec:
  serviceName: ercs-master
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: ercs
      app.kubernetes.io/component: master
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ercs
        app.kubernetes.io/component: master
    spec:
      restartPolicy: Always
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      initContainers:
        - name: curve-keys
          image: ercs:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c", "cp /etc/ercs/curve-secret/master.key /etc/ercs/curve-secret/worker.pub /run/ercs/curve/ && chmod 600 /run/ercs/curve/*"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: curve-secret
              mountPath: /etc/ercs/curve-secret
              readOnly: true
            - name: curve
              mountPath: /run/ercs/curve
      containers:
        - name: master
          image: ercs:0.1.0
          imagePullPolicy: IfNotPresent
          # The shell passes SIGTERM on to the master (a PID 1 without a handler
          # would ignore it) and keeps the pod up once the sweep is finished,
          # instead of a restart loop of "already finished" runs.
          command: ["/bin/sh", "-c"]
          args:
            - |
              ercs-master run --sweep /etc/ercs/sweep/sweep.toml --db /var/lib/ercs/ercs.db --bind tcp://0.0.0.0:5555 \
                --curve-secret-key /run/ercs/curve/master.key --curve-allow /run/ercs/curve/worker.pub &
              pid=$!
              trap 'kill -TERM $pid' TERM INT
              rc=
              until [ -n "$rc" ]; do wait $pid; s=$?; kill -0 $pid 2>/dev/null || rc=$s; done
              [ $rc -eq 0 ] || exit $rc
              echo "sweep finished; results in /var/lib/ercs/ercs.db"
              trap 'exit 0' TERM INT
              while :; do sleep 3600 & wait $!; done
          ports:
            - name: zmq
              containerPort: 5555
              protocol: TCP
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/ercs
            - name: sweep
              mountPath: /etc/ercs/sweep
              readOnly: true
            - name: curve
              mountPath: /run/ercs/curve
              readOnly: true
      volumes:
        - name: sweep
          configMap:
            name: ercs-sweep
        - name: curve-secret
          secret:
            secretName: ercs-curve-master
            defaultMode: 0400
        - name: curve
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 1Gi
