# kubectl apply -k deploy/k8s   (the Secret first: secret.example.yaml, README.md "Running on many
# machines"). The Secret is not listed here, so that applying this never overwrites the real one.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
# The image that `docker build -t rollout .` makes; point it at your registry here.
images:
  - name: rollout
    newName: rollout
    newTag: latest
