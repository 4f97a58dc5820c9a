# ERCS workers on Kubernetes: a Deployment of stateless workers connecting to
# the ercs-master Service (ercs-master.yaml, which lists the setup). Scale with
#   kubectl scale deployment ercs-worker --replicas=16
# One worker evaluates one job at a time, so each requests one CPU. A worker
# leaves (exit 0) when the master says bye and is restarted by the kubelet; it
# then reconnects until a master is back. See docs/cluster.md.
#
# CURVE: the Secret ercs-curve-worker holds worker.key (whose public half,
# worker.pub, is the master's allow-list) and master.pub. It is mounted
# read-only with defaultMode 0400; the kubelet makes the files group-readable
# for the fsGroup (0440), which ercs-worker refuses for a secret key (0400 or
# 0600 is required), so an init container copies them to a private in-memory
# folder with mode 0600.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ercs-worker
  labels:
    app.kubernetes.io/name: ercs
    app.kubernetes.io/component: worker
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: ercs
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ercs
        app.kubernetes.io/component: worker
    spec:
      restartPolicy: Always
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      initContainers:
        - name: curve-keys
          image: ercs:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c", "cp /etc/ercs/curve-secret/worker.key /etc/ercs/curve-secret/master.pub /run/ercs/curve/ && chmod 600 /run/ercs/curve/*"]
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
        - name: worker
          image: ercs:0.1.0
          imagePullPolicy: IfNotPresent
          command:
            - ercs-worker
            - serve
            - --connect
            - tcp://ercs-master:5555
            - --curve-server-key
            - /run/ercs/curve/master.pub
            - --curve-secret-key
            - /run/ercs/curve/worker.key
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 512Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: curve
              mountPath: /run/ercs/curve
              readOnly: true
      volumes:
        - name: curve-secret
          secret:
            secretName: ercs-curve-worker
            defaultMode: 0400
        - name: curve
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
